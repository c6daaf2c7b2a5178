"""specc.synth: solving GR(1) games on BDDs (dd.cudd by default, dd.autoref selectable).

`solve(game, init=...)` decides realizability with the Piterman-Pnueli-Sa'ar
fixpoint and returns a `Solution` with the winning region and the iterates
kept for strategy extraction.  Imports only `specc.compiler` (its `Game`).
"""
from .gr1 import Iterates, Solution, cpre, solve
from . import vacuity
from .initial import ALIASES, SEMANTICS, canonical_semantics, check_initial

__all__ = ["solve", "cpre", "Solution", "Iterates", "SEMANTICS", "ALIASES",
           "canonical_semantics", "check_initial", "vacuity"]
