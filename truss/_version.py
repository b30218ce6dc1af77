"""The toolkit's version (one place; ``truss.__version__`` re-exports it)."""

__version__ = "0.1.0"
