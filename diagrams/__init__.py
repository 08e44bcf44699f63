"""Builders, scenarios and the command line (python -m diagrams)."""
