"""Test-suite wide set-up, and what several test files share.

Shared (test files import them: `from conftest import compile_example, SMALL`):

    ROOT, EXAMPLES              the checkout and its `examples/` folder
    SMALL                       the small examples with several goals each, which the
                                strategy, minimisation, codegen, DOT and JSON tests
                                run on
    RING                        a spec of a robot that must visit both ends of a line
                                of four cells: its closed loop has cycles through both
                                goals (the strategy and verifier tests)
    compile_example(name, ...)  the game of `examples/<name>`, compiled afresh

Hypothesis (>= 6.131) mixes into its draws *local constants*: literals it collects
from every project module loaded so far.  Our hypothesis tests are derandomized
so that CI sees the examples we see, but with local constants the examples of one
test change whenever another test module is imported first, or any literal in
specc changes.  The suite pins that pool to empty, so that a test's examples
depend only on its own code and hypothesis' version.  (A private hook: if a
hypothesis version moves it, nothing is patched and the tests still run.)
"""
import pathlib

from specc.compiler import Game, compile_text

try:
    from hypothesis.internal.conjecture import providers as _providers
except ImportError:  # pragma: no cover
    _providers = None

if _providers is not None and hasattr(_providers, "_get_local_constants") \
        and hasattr(_providers, "Constants"):
    _EMPTY = _providers.Constants()
    _providers._get_local_constants = lambda: _EMPTY


ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
SMALL = ["arbiter.gr1", "grid_robot.gr1", "until.gr1"]
RING = """
env go : bool
sys pos : 0..3
guarantee always pos' = pos | pos' = pos + 1 | pos' = pos - 1
guarantee always eventually pos = 0
guarantee always eventually pos = 3
"""


def compile_example(name: str, **kw) -> Game:
    """The game of `examples/<name>`, compiled afresh (a game is not shared between tests:
    solving reorders its BDD manager), its file named by its path as the CLI names it."""
    path = EXAMPLES / name
    return compile_text(path.read_text(encoding="utf-8"), str(path), **kw)
