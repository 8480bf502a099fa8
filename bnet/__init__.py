"""bnet: behavior networks for service robots (King et al.), as a language, compiler and runtime."""

__version__ = "0.1.0"
