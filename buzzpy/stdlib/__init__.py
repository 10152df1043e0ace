"""Buzz's built-in globals (REFERENCE §8) and the bundled Buzz libraries (bzz/)."""
