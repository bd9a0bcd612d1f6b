"""Jinja2 templates of the generated GLSL, shipped inside the package as ``sdflang.templates``."""
