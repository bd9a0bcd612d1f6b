"""The version of sdflang (a leaf module: the generated files' banners and --version read it)."""

__version__ = "0.1.0"
