"""The package version, in a module of its own so that the CLI can show it
without importing anything else."""

VERSION = "0.1.0"
