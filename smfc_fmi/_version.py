"""The package version (also part of every FMU cache key)."""

__version__ = "0.1.0"
