"""buzzpy.hal: the hardware layer for real robots (not implemented yet)."""
