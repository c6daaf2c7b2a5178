"""specc.compiler: from the AST to a bit-blasted GR(1) game.

Passes: `elaborate` (names, constants, defines, quantifiers, arrays, types,
transition systems) -> `classify` (GR(1) parts, LTL patterns with monitors,
type rules) -> `build_game` (BDDs on a `BDDBackend`); `parse_defines` reads the
`-D NAME=VALUE` overrides `elaborate` takes.  Imports only `specc.lang`.
"""
from . import ir
from .bdd import BACKENDS, BDDBackend, make_backend
from .defines import parse_defines
from .elaborate import Model, Property, elaborate
from .evaluate import codes, compile_formula, decode, evaluate
from .game import Game, build_game, compile_spec, compile_text
from .monitor import Event, PropertyInfo, SpecMonitor
from .symbols import Variable
from .temporal import Constraint, GR1Spec, classify

__all__ = [
    "ir", "elaborate", "classify", "build_game", "compile_spec", "compile_text",
    "Model", "Property", "GR1Spec", "Constraint", "Game", "Variable",
    "BDDBackend", "make_backend", "BACKENDS", "parse_defines",
    "SpecMonitor", "Event", "PropertyInfo", "compile_formula", "evaluate", "codes", "decode",
]
