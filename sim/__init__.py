"""buzzpy.sim: the 2-D swarm simulator (pymunk physics, numpy sensors) hosting Buzz robots."""
