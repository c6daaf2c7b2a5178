"""Importing `dd` without networkx: the BDD managers' share of start-up.

dd 0.6.0 imports networkx, optionally, in `dd/_utils.py` (for `dd.bdd.to_nx`,
which specc never calls), and networkx imports a few hundred modules: about
0.15 s of a `specc check` process whose whole budget is 0.38 s (Slugs on the
thesis spec, issue 13), more than dd itself.  `import_dd` imports a dd module
with networkx hidden (`sys.modules["networkx"] = None`, the documented way to
make an import fail), which dd treats as networkx being absent, and then
points dd's one networkx look-up (`dd._utils.import_module`) at a real import,
so `dd.bdd.to_nx` keeps working: it imports networkx when it is called.

The ImportError dd keeps loses its traceback: that traceback would keep alive
the frames that made the first BDD manager, and with them the BDDs they built
(`import_dd`).

When networkx is already loaded (a test, `specc synth` after the verifier
ran), nothing is hidden.  A dd whose `_utils` has no such look-up is imported
as usual: the hiding only ever makes dd see networkx as not installed.
"""
from __future__ import annotations

import importlib
import sys
from types import ModuleType

__all__ = ["import_dd"]

_HIDDEN = "networkx"


def import_dd(module: str) -> ModuleType:
    """`import module` (`dd.cudd`, `dd.autoref`, ...) without importing networkx."""
    if module in sys.modules or _HIDDEN in sys.modules:
        return importlib.import_module(module)
    # None makes `import networkx` raise ImportError (the import system's documented
    # convention, which typeshed's dict[str, ModuleType] for sys.modules leaves out)
    sys.modules[_HIDDEN] = None  # type: ignore[assignment]
    try:
        mod = importlib.import_module(module)
    finally:
        if sys.modules.get(_HIDDEN, ...) is None:
            del sys.modules[_HIDDEN]
    utils = sys.modules.get("dd._utils")
    if utils is not None and getattr(utils, "_nx", ...) is None and \
            callable(getattr(utils, "import_module", None)):
        # dd saw no networkx: its one look-up now imports it on demand
        setattr(utils, "import_module", importlib.import_module)
    error = getattr(utils, "_nx_error", None)
    if isinstance(error, BaseException):
        # dd keeps the ImportError (`_nx_error`) for ever, and its traceback the frames
        # of this import, whose callers are the frames of whoever made the first BDD
        # manager: `build_game`'s, with every BDD it built on the way.  Kept alive,
        # those nodes slowed every later reordering and swayed its choices (the first
        # game of a process solved 3x slower than the next one on a SYNTECH spec)
        error.__traceback__ = None
        error.__context__ = None
    return mod
