"""buzzpy's REPL and swarm debugger: ``console`` (entries and commands), ``targets`` (what
entries run in), ``swarm`` (a running swarm: stepping, robots, breakpoints, watches),
``terminal`` (prompt or pipe)."""
