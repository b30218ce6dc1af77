"""The toolkit's version (the one place it is written; ``pyproject.toml`` states the same)."""

__version__ = "0.1.0"
