"""Declarative scenes read from TOML: each uses only the rooms it needs."""
