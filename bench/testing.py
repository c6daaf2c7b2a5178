"""Traces per second drawn and checked by specc.testing, against a naive baseline.

    python bench/testing.py [--traces N] [--length L] [--spec FILE]

For the HSR spec (default) and the generated Python controller, per mode:

  specc      `check_controller` on `TracePlan`s: move lists cached per
             closed-loop state, monitor verdicts memoised per transition
  naive      the same plans, realised without caches: each step builds the
             BDD cube of the current state, restricts the move tier to it and
             enumerates the moves (`SpecModel` with its caches cleared before
             every step), and judges the step with a fresh `SpecMonitor` call
  +hypo      specc through hypothesis (`@given(env_traces(...))`, derandomized):
             what a user's test suite sees, drawing included

Plans are drawn from a seeded RNG (not hypothesis) for the first two rows, so
both realise exactly the same traces (the script checks that they agree).
"""
from __future__ import annotations

import argparse
import pathlib
import random
import time

from hypothesis import HealthCheck, given, settings

from specc.controllers import SpecBundle
from specc.testing import TracePlan, check_controller, env_traces, model_of
from specc.testing import run as _run

ROOT = pathlib.Path(__file__).resolve().parent.parent


def plans(mode: str, n: int, length: int, seed: int = 1) -> list[TracePlan]:
    rng = random.Random(seed)
    return [TracePlan(mode, rng.randbytes(3), rng.randbytes(3 * rng.randint(0, length)),
                      rng.randbytes(3 * 64) if mode == "fair" else b"",
                      8 * length + 64 if mode == "fair" else 0) for _ in range(n)]


class _Naive:
    """Patch the model so that nothing is cached: every step asks the BDDs and the monitor."""

    def __init__(self, model):
        self.model = model

    def __enter__(self):
        m = self.model
        self.saved = {k: getattr(m, k) for k in ("moves", "goal_moves", "hard_moves")}
        for k, fn in self.saved.items():
            def fresh(*a, _fn=fn):
                m._moves.clear(), m._goal_moves.clear(), m._hard_moves.clear()
                return _fn(*a)
            setattr(m, k, fresh)
        self.trans, self.starts = m.transitions, m.starts
        m.transitions, m.starts = _Forget(), _Forget()
        return self

    def __exit__(self, *exc):
        m = self.model
        for k in self.saved:
            delattr(m, k)
        m.transitions, m.starts = self.trans, self.starts


class _Forget(dict):
    def __setitem__(self, k, v):
        pass


def timed(model, make, ps) -> tuple[float, int, list]:
    t = time.perf_counter()
    steps, ends = 0, []
    for p in ps:
        tr = check_controller(model, make(), p)
        steps += tr.steps
        ends.append((tr.end, tr.steps))
    return time.perf_counter() - t, steps, ends


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traces", type=int, default=2000)
    ap.add_argument("--length", type=int, default=30)
    ap.add_argument("--spec", default=str(ROOT / "examples" / "hsr_delivery.gr1"))
    a = ap.parse_args(argv)
    b = SpecBundle.from_file(a.spec)
    t = time.perf_counter()
    model = model_of(b)
    print(f"spec {a.spec}: model (regions, fixpoints) {time.perf_counter() - t:.3f} s; "
          f"{a.traces} traces per mode, prefix length 0..{a.length}; generated Python controller")
    make = lambda: b.controller("python")  # noqa: E731
    print(f"{'mode':12} {'specc tr/s':>11} {'steps/s':>10} {'naive tr/s':>11} {'speed-up':>9} "
          f"{'+hypo tr/s':>11} {'mean steps':>11}")
    for mode in ("safe", "fair", "adversarial"):
        ps = plans(mode, a.traces, a.length)
        timed(model, make, ps[: a.traces // 10])  # warm the caches a little, as a suite would
        dt, steps, ends = timed(model, make, ps)
        few = ps[: max(a.traces // 20, 20)]
        with _Naive(model):
            ndt, _nsteps, nends = timed(model, make, few)
        if nends != ends[:len(few)]:
            raise SystemExit("the naive baseline realised different traces: a bug")
        count = {"n": 0}

        @settings(max_examples=a.traces // 4, derandomize=True, database=None, deadline=None,
                  suppress_health_check=list(HealthCheck))
        @given(env_traces(model, length=a.length, mode=mode))
        def through_hypothesis(plan):
            check_controller(model, make(), plan)
            count["n"] += 1

        t = time.perf_counter()
        through_hypothesis()
        hdt = time.perf_counter() - t
        rate, nrate = a.traces / dt, len(few) / ndt
        print(f"{mode:12} {rate:11.0f} {steps / dt:10.0f} {nrate:11.0f} {rate / nrate:8.1f}x "
              f"{count['n'] / hdt:11.0f} {steps / a.traces:11.1f}")
    print(f"cached: {model.cache_info()['states']} states' move lists, "
          f"{len(model.transitions)} judged transitions")
    assert _run  # the engine measured above


if __name__ == "__main__":
    main()
