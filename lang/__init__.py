"""specc.lang: the `.gr1` language — grammar, AST, parser and diagnostics.

Owns the text side of the pipeline (lang -> compiler -> synth -> codegen ->
runtime) and imports nothing else of specc.
"""
from . import ast
from .errors import (Diagnostic, Location, SpeccError, SpeccGR1Error, SpeccNameError,
                     SpeccRangeError, SpeccSyntaxError, SpeccTypeError, SpeccUnsupportedError,
                     SpeccUsageError, render)
from .numbers import MAX_INT_DIGITS
from .parser import grammar_text, parse

__all__ = [
    "ast", "parse", "grammar_text", "render",
    "Location", "Diagnostic", "SpeccError", "SpeccSyntaxError", "SpeccNameError",
    "SpeccTypeError", "SpeccRangeError", "SpeccGR1Error", "SpeccUsageError",
    "SpeccUnsupportedError", "MAX_INT_DIGITS",
]
