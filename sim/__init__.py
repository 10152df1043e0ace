"""buzzpy.sim: the 2-D swarm simulator (not implemented yet)."""
