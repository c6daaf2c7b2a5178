"""Test-suite wide set-up.

Hypothesis (>= 6.131) mixes into its draws *local constants*: literals it collects
from every project module loaded so far.  Our hypothesis tests are derandomized
so that CI sees the examples we see, but with local constants the examples of one
test change whenever another test module is imported first, or any literal in
specc changes.  The suite pins that pool to empty, so that a test's examples
depend only on its own code and hypothesis' version.  (A private hook: if a
hypothesis version moves it, nothing is patched and the tests still run.)
"""
try:
    from hypothesis.internal.conjecture import providers as _providers
except ImportError:  # pragma: no cover
    _providers = None

if _providers is not None and hasattr(_providers, "_get_local_constants") \
        and hasattr(_providers, "Constants"):
    _EMPTY = _providers.Constants()
    _providers._get_local_constants = lambda: _EMPTY
