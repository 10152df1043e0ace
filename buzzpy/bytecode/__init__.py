"""Buzz bytecode: the instruction table, the .bo/.bdb files and the .basm text."""
