"""The thesis's HSR experiments (Schlossman 2019, 3.4.3) in simulation: 30-minute shifts of
the synthesized controller against the simulated work cell (runtime/hsr_sim.py).

    python examples/hsr_shift.py OUT_DIR [--seed S] [--minutes M] [--controller-form F]

1. robustness test (Fig. 3.7): initial backlog 40 %, people in the corridor, a
   3-minute break of the worker 15 minutes into the shift
2. initial backlog 30 % (Fig. 3.8)
3. initial backlog 86.7 % (Fig. 3.9)
4. robustness mode: the 40 % shift again with a person breaking an obstacle
   assumption in 10 % of the steps, under each policy (stop, hold, recover)

Prints one summary line per run and writes OUT_DIR/<name>.png (the figure) and
OUT_DIR/<name>.jsonl (the trace, replayable with `specc replay`).  docs/hsr-sim.md
quotes its output.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import pathlib

from specc.controllers import SpecBundle
from specc.runtime import Executor, TraceWriter, make_hsr_plant, parse_breaks
from specc.runtime.plot import plot_hsr

SPEC = pathlib.Path(__file__).resolve().parent / "hsr_delivery.gr1"

EXPERIMENTS = [  # name, initial backlog %, breaks, violation rate, policy, controller form
    ("shift_40pct_break", 40.0, "t=900:180", 0.0, "stop", None),
    ("shift_30pct", 30.0, "", 0.0, "stop", None),
    ("shift_86pct", 86.7, "", 0.0, "stop", None),
    ("robust_stop", 40.0, "", 0.1, "stop", None),
    ("robust_hold", 40.0, "", 0.1, "hold", None),
    ("robust_recover", 40.0, "", 0.1, "recover", "interpreted"),
]


def run_experiment(bundle: SpecBundle, name: str, backlog: float, breaks: str, rate: float,
                   policy: str, form: str, *, seed: int, minutes: float, out_dir: str) -> dict:
    consts = dict(bundle.game.spec.consts)
    plant = make_hsr_plant(consts, seed=seed, backlog_init=backlog,
                           breaks=parse_breaks(breaks), obstacle_rate=rate)
    header = {"spec": bundle.file, "sha256": hashlib.sha256(bundle.text.encode()).hexdigest(),
              "defines": {}, "consts": consts, "init": bundle.init,
              "strategy_seed": bundle.seed, "controller": form, "policy": policy,
              "plant": "hsr-sim", "plant_options": {"seed": seed, "backlog_init": backlog,
                                                    "breaks": breaks, "obstacle_rate": rate}}
    with open(os.path.join(out_dir, name + ".jsonl"), "w", encoding="utf-8") as f:
        ex = Executor(bundle.controller(form), plant, monitor=bundle.monitor(), policy=policy,
                      trace=TraceWriter(f, header))
        result = ex.run(until=minutes * 60.0)
    plot_hsr(result, os.path.join(out_dir, name + ".png"),
             title=f"{name}: BL_init {backlog:g} %, seed {seed}, policy {policy}")
    s = result.summary()
    return {"name": name, **s}


def _line(s: dict) -> str:
    inj = s["violations_injected"]
    first = s["assumption_violations"][0] if s["assumption_violations"] else None
    return (f"{s['name']:<18} {s['status']:<9} steps {s['steps']:>3}  t {s['time_s'] / 60:5.1f} min"
            f"  deliveries {s['deliveries']:>2}  drop-offs {s['dropoffs']:>2}"
            f" (retries {s['dropoff_retries']})  BL {s['backlog_min']}..{s['backlog_max']}"
            f" ({s['backlog_min_pct']}..{s['backlog_max_pct']} %)  breaks {s['breaks']}"
            f"  people {s['people']} (seen {s['obstacles_seen']})"
            f"  injected d1/d2 {inj['d1_not_in_the_way']}/{inj['d2_moves_on']}"
            f"  assumption events {len(s['assumption_violations'])}"
            f"  guarantee events {len(s['guarantee_violations'])}"
            f"  holds {s['holds']}  recoveries {s['recoveries']}"
            + (f"  first: step {first['step']} `{first['property']}`" if first else ""))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", help="folder for the figures and traces")
    ap.add_argument("--seed", type=int, default=1, help="the plant's seed (default 1)")
    ap.add_argument("--minutes", type=float, default=30.0, help="shift length (default 30)")
    ap.add_argument("--controller-form", default="python",
                    choices=("interpreted", "python", "c"),
                    help="controller for the runs that do not need `recover` (default python)")
    args = ap.parse_args(argv)
    os.makedirs(args.out_dir, exist_ok=True)
    bundle = SpecBundle.from_file(str(SPEC))
    for name, backlog, breaks, rate, policy, form in EXPERIMENTS:
        s = run_experiment(bundle, name, backlog, breaks, rate, policy,
                           form or args.controller_form, seed=args.seed,
                           minutes=args.minutes, out_dir=args.out_dir)
        print(_line(s))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
