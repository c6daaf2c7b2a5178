"""specc: a specification compiler for robot controllers (GR(1) synthesis).

The pipeline runs one way: `specc.lang` (text -> AST) -> `specc.compiler`
(AST -> bit-blasted GR(1) game) -> `specc.synth` (game -> verdict, winning
region, strategies) -> code generation -> `specc.runtime`.  The root exception
of everything a user can cause is `SpeccError`.
"""
from specc.lang.errors import SpeccError

__version__ = "0.1.0"

__all__ = ["SpeccError", "__version__"]
