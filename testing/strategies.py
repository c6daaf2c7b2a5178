"""Hypothesis strategies of environment traces: `env_traces(spec, length=..., mode=...)`.

The environment's moves depend on the closed-loop state, which includes the
controller's outputs, so a trace cannot be fixed before the controller runs.
What hypothesis draws is therefore a `TracePlan`: the environment's *choices*,
three bytes per step, which `check_controller` realises against a controller
step by step (`run.realise`).  In each state the model offers a sorted list of
moves (`model.SpecModel`: inputs allowed by the assumptions that keep the
environment able to move, tiered robust / live / legal); a choice picks one:

    bytes (a, b, c)    a >= 224: a boundary move, the first one in which input
                       number b (mod the number of inputs) takes its least (c
                       even) or greatest (c odd) value among the moves
                       otherwise: move number (256 b + c) mod len(moves)
    adversarial        the moves are sorted hardest first, and a < 128 picks
                       among the three hardest

Hypothesis shrinks a plan toward fewer steps and zero bytes, that is toward a
short trace of first moves, so a counterexample comes out minimal.

Modes:

    safe         `length` steps (hypothesis picks 0..length) of live moves
    fair         a lasso: a prefix as in safe mode while pursuing the
                 environment's justice goals in turn, then a loop phase in
                 which the environment follows a fixed policy until the closed
                 loop repeats (at most `max_loop` steps); liveness is judged
                 on the loop when every environment goal holds in it
    adversarial  safe, with the moves that give the controller the most ways
                 to leave its winning region first
"""
from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

from specc.lang import SpeccUsageError

from .model import model_of

__all__ = ["TracePlan", "env_traces", "MODES"]

MODES = ("safe", "fair", "adversarial")


@dataclass(frozen=True)
class TracePlan:
    """The environment's choices for one trace (module docstring); realise with `check_controller`."""

    mode: str
    init: bytes  # the choice of the initial inputs (3 bytes)
    steps: bytes  # 3 bytes per step of the prefix
    loop: bytes = b""  # fair: the loop policy's choices, 3 bytes per new state
    max_loop: int = 0  # fair: the loop phase's budget of steps

    @property
    def length(self) -> int:
        return len(self.steps) // 3

    def __repr__(self) -> str:  # what hypothesis prints for a falsifying example
        extra = f", loop={self.loop!r}, max_loop={self.max_loop}" if self.mode == "fair" else ""
        return f"TracePlan(mode={self.mode!r}, init={self.init!r}, steps={self.steps!r}{extra})"


def _bytes(n: int):
    return st.binary(min_size=3 * n, max_size=3 * n)


def env_traces(spec, *, length: int = 30, mode: str = "safe", max_loop: int | None = None,
               loop_choices: int = 64):
    """A hypothesis strategy of `TracePlan`s for `spec` (a `SpecModel`, `Game`, bundle or path).

    `length` bounds the steps of the prefix; for `fair` plans `max_loop`
    (default 8 * length + 64) bounds the loop phase and `loop_choices` the
    drawn policy choices (states seen later take their first move)."""
    if mode not in MODES:
        raise SpeccUsageError(f"unknown trace mode {mode!r}; use one of " + ", ".join(MODES))
    if length < 0:
        raise SpeccUsageError(f"the trace length must be at least 0, not {length}")
    model_of(spec)  # check the spec now, and prepare its model once
    budget = 8 * length + 64 if max_loop is None else max_loop
    prefix = st.integers(0, length).flatmap(_bytes)
    if mode == "fair":
        loop = _bytes(loop_choices)
    else:
        loop = st.just(b"")
    return st.builds(TracePlan, st.just(mode), _bytes(1), prefix, loop,
                     st.just(budget if mode == "fair" else 0))
