"""Subcommands of the ``iapf`` CLI, one module each, found automatically."""
