"""The ``buzzpy`` command line: one module per command, imported only when used."""
