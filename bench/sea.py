"""Time the SEA planner (specc.planners.sea) on the Draco leg and print a table.

    python bench/sea.py [--discretization thesis-code|zoh] [--repeat K]
                        [--backends highs,highs-coeff,cvxpy,cvxpy-rebuild]
    python bench/sea.py --results

`--results` prints instead the planner's numbers quoted in docs/sea.md: V* and
iterations of Draco (compliant, rigid, warm start; both discretisations; the
zoh rigid case with and without a shrinking trust region), the largest state
difference from the stored optimal trajectories, and the P170 testbed.

Rows: compliant and rigid Draco, each with every LP backend, in one process.
`highs` is the planner's default (the LP assembled once, the whole matrix passed
again each iteration, warm-started from the previous basis); `highs-coeff`
writes only the changed coefficients with `changeCoeff`; `cvxpy` is one DPP
problem with Parameters; `cvxpy-rebuild` is the baseline, a fresh cvxpy problem
every iteration as a user would first write it.  Columns: V*, iterations, the
whole solve (setup included) in s, the mean per-iteration time of each phase
in ms, and the speed-up over the baseline.  The fast backends are run `repeat`
times and the fastest total is shown; the baseline once.
"""
from __future__ import annotations

import argparse
import pathlib

import numpy as np

from specc.planners.sea import LP_BACKENDS, draco_leg, plan, shrinking_trust_region, taurus_arm

BASELINE = "cvxpy-rebuild"
CORPUS = pathlib.Path(__file__).resolve().parents[1] / "tests" / "corpus" / "sea"


def results() -> None:
    """The numbers of docs/sea.md, each computed here by the planner."""
    robot = draco_leg()
    stored = {False: "draco_compliant_X_stored.csv", True: "draco_rigid_Z_stored.csv"}
    print(f"{'robot':<6} {'disc':<12} {'case':<24} {'V*':>9} {'iter':>4} {'conv':>4} "
          f"{'max|x - stored|':>15}")

    def row(name, disc, case, res, rigid=None):
        err = "-"
        if rigid is not None and disc == "thesis-code" and (CORPUS / stored[rigid]).exists():
            X = np.loadtxt(CORPUS / stored[rigid], delimiter=",", comments="#")[:, 1:]
            err = f"{np.abs(res.x - X).max():.2e}"
        print(f"{name:<6} {disc:<12} {case:<24} {res.v_star:9.5f} {res.iterations:4d} "
              f"{'yes' if res.converged else 'no':>4} {err:>15}", flush=True)
        return res

    for disc in ("thesis-code", "zoh"):
        c = row("draco", disc, "compliant", plan(robot, discretization=disc), False)
        r = row("draco", disc, "rigid", plan(robot, rigid=True, discretization=disc), True)
        if not r.converged:
            v = [rec.v_star for rec in r.log[-2:]]
            print(f"{'':<6} {'':<12} {'  last two V*':<24} {v[0]:9.5f} {v[1]:9.5f}")
        row("draco", disc, "rigid, shrinking TR", plan(
            robot, rigid=True, discretization=disc,
            trust_region=shrinking_trust_region(0.1, factor=0.5)))
        row("draco", disc, "compliant from rigid", plan(robot, discretization=disc, warm_start=r))
        if r.converged:
            print(f"{'':<6} {disc:<12} {'  compliant / rigid':<24} {c.v_star / r.v_star:9.4f}")
    arm = taurus_arm()
    for disc in ("zoh", "thesis-code"):
        row("p170", disc, "compliant", plan(arm, discretization=disc))
        row("p170", disc, "rigid", plan(arm, rigid=True, discretization=disc))


def run(robot, rigid: bool, discretization: str, backend: str, repeat: int):
    best = None
    for _ in range(1 if backend == BASELINE else repeat):
        res = plan(robot, rigid=rigid, discretization=discretization, backend=backend)
        if best is None or res.time_total < best.time_total:
            best = res
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--discretization", default="thesis-code", choices=["thesis-code", "zoh"])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backends", default=",".join(LP_BACKENDS))
    ap.add_argument("--results", action="store_true", help="print the planner's numbers instead")
    args = ap.parse_args(argv)
    if args.results:
        results()
        return 0
    backends = args.backends.split(",")
    robot = draco_leg()
    head = (f"{'case':<10} {'backend':<14} {'V* m/s':>8} {'iter':>4} {'conv':>4} {'total s':>8} "
            f"{'setup s':>7} {'lin ms':>7} {'upd ms':>7} {'solve ms':>8} {'vs base':>8}")
    print(f"Draco, discretization={args.discretization}, best of {args.repeat} "
          f"(baseline once); per-iteration times are means")
    print(head)
    print("-" * len(head))
    for rigid in (False, True):
        rows = {b: run(robot, rigid, args.discretization, b, args.repeat) for b in backends}
        base = rows.get(BASELINE)
        for b, res in rows.items():
            ph = res.phase_times()
            k = res.iterations
            ratio = f"{base.time_total / res.time_total:7.1f}x" if base is not None else "      -"
            print(f"{'rigid' if rigid else 'compliant':<10} {b:<14} {res.v_star:8.5f} {k:4d} "
                  f"{'yes' if res.converged else 'no':>4} {res.time_total:8.3f} {res.time_setup:7.3f} "
                  f"{1e3 * ph['linearize'] / k:7.2f} {1e3 * ph['update'] / k:7.2f} "
                  f"{1e3 * ph['solve'] / k:8.2f} {ratio:>8}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
