"""specc.compiler: from the AST to a bit-blasted GR(1) game.

Passes: `elaborate` (names, constants, defines, quantifiers, arrays, types,
transition systems) -> `classify` (GR(1) parts, LTL patterns with monitors,
type rules) -> `build_game` (BDDs on a `BDDBackend`); `parse_defines` reads the
`-D NAME=VALUE` overrides `elaborate` takes.  Imports only `specc.lang`.

Names load their module on first use (`specc.lang.lazy`): `specc check` needs
no monitor, and `specc --version` none of this.  `elaborate` and `evaluate` are
functions in modules of the same name, so they are imported with the package.
"""
from typing import TYPE_CHECKING

from specc.lang.lazy import exports

from .elaborate import Model, Property, elaborate
from .evaluate import codes, compile_formula, decode, evaluate

if TYPE_CHECKING:
    from . import ir
    from .bdd import BACKENDS, BDDBackend, cudd_manager, make_backend
    from .defines import parse_defines
    from .game import Game, build_game, compile_spec, compile_text
    from .monitor import Event, PropertyInfo, SpecMonitor
    from .symbols import Variable
    from .temporal import Constraint, GR1Spec, classify

__all__ = [
    "ir", "elaborate", "classify", "build_game", "compile_spec", "compile_text",
    "Model", "Property", "GR1Spec", "Constraint", "Game", "Variable",
    "BDDBackend", "make_backend", "cudd_manager", "BACKENDS", "parse_defines",
    "SpecMonitor", "Event", "PropertyInfo", "compile_formula", "evaluate", "codes", "decode",
]

__getattr__, __dir__ = exports(__name__, {
    "ir": None,
    "BACKENDS": "bdd", "BDDBackend": "bdd", "make_backend": "bdd", "cudd_manager": "bdd",
    "parse_defines": "defines",
    "Game": "game", "build_game": "game", "compile_spec": "game", "compile_text": "game",
    "Event": "monitor", "PropertyInfo": "monitor", "SpecMonitor": "monitor",
    "Variable": "symbols",
    "Constraint": "temporal", "GR1Spec": "temporal", "classify": "temporal",
})
