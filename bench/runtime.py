"""Simulated steps per second: the 30-minute HSR shift with each controller form.

    python bench/runtime.py [--shifts K] [--minutes M] [--no-monitor]

Runs the shift of docs/hsr-sim.md (obstacles, a 3-minute break at 40 % backlog)
K times (seeds 0..K-1) with every controller form, the interpreted strategy (BDD
queries per step) as the baseline in the same process, and prints a table:
steps per second of the whole loop (plant + monitor + controller + records),
the controller's share, and the speed-up over the baseline.  Building the
controllers (solve, extract, minimise, generate, gcc) is timed separately.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from specc.controllers import SpecBundle  # noqa: E402
from specc.runtime import run  # noqa: E402
from specc.runtime.hsr_sim import make_hsr_plant, parse_breaks  # noqa: E402


class Timed:
    """Wraps a controller and adds up the time spent in reset/step."""

    def __init__(self, inner):
        self.inner, self.spent = inner, 0.0
        self.schema = getattr(inner, "schema", None)

    def reset(self, x):
        t = time.perf_counter()
        try:
            return self.inner.reset(x)
        finally:
            self.spent += time.perf_counter() - t

    def step(self, x):
        t = time.perf_counter()
        try:
            return self.inner.step(x)
        finally:
            self.spent += time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shifts", type=int, default=5)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--no-monitor", action="store_true", help="run without the monitor")
    args = ap.parse_args()

    t = time.perf_counter()
    b = SpecBundle.from_file(str(ROOT / "examples" / "hsr_delivery.gr1"))
    build = {"solve+extract+verify": time.perf_counter() - t}
    for form in ("interpreted", "python", "c"):
        t = time.perf_counter()
        b.controller(form)
        build[form] = time.perf_counter() - t
    print("build    " + ", ".join(f"{k} {v:.2f} s" for k, v in build.items()))

    for form in ("interpreted", "python", "c"):  # warm-up: first-call costs stay out
        run(b.controller(form), make_hsr_plant(b.game.spec.consts, seed=99),
            monitor=b.monitor(), until=600)
    rows = []
    for form in ("interpreted", "python", "c"):
        steps = wall = ctl_time = 0.0
        violations = 0
        for seed in range(args.shifts):
            plant = make_hsr_plant(b.game.spec.consts, seed=seed,
                                   breaks=parse_breaks("40%:180"))
            ctl = Timed(b.controller(form))
            mon = None if args.no_monitor else b.monitor()
            res = run(ctl, plant, monitor=mon, policy="hold", until=args.minutes * 60)
            steps += res.steps
            wall += res.wall_s
            ctl_time += ctl.spent
            violations += len(res.guarantee_violations) + len(res.assumption_violations)
        rows.append((form, int(steps), wall, ctl_time, violations))

    base = rows[0][1] / rows[0][2]
    print(f"\n{args.shifts} shifts of {args.minutes:g} simulated minutes "
          f"(HSR, obstacles, a 3-minute break at 40 %), "
          f"monitor {'off' if args.no_monitor else 'on'}")
    print(f"{'form':<12} {'steps':>7} {'wall s':>8} {'steps/s':>10} {'controller':>11} "
          f"{'us/step':>8} {'speed-up':>9} {'events':>7}")
    for form, steps, wall, ctl_time, violations in rows:
        rate = steps / wall
        print(f"{form:<12} {steps:>7} {wall:>8.3f} {rate:>10.0f} {ctl_time / wall:>10.0%} "
              f"{1e6 * ctl_time / steps:>8.1f} {rate / base:>8.1f}x {violations:>7}")
    print("\n(controller: the share of the loop spent in reset/step; us/step: the "
          "controller's time per step; baseline: interpreted)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
