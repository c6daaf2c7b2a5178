"""Time the phases of `specc check` (parse, compile, fixpoint) and print a table.

    python bench/check.py [--repeat K] [--backend cudd|autoref] [--quick]

Rows: every example in examples/*.gr1, then the HSR work-delivery family for
growing numbers of positions and backlog resolutions (constants of
examples/hsr_delivery.gr1 overridden with -D).  The fixpoint is timed twice in
the same process: specc's default engine (partitioned transition relation, early
quantification, the gr1x techniques of `synth/gr1.py`) and a textbook fixpoint
(monolithic relation, no X recycling, none of the default's shortcuts), with the
ratio; `bench/gr1.py` compares the default with the earlier engine ("baseline").  No target is enforced; figures are
for the closing notes and docs, and anyone can rerun them.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

from specc.compiler import compile_spec
from specc.lang import SpeccError, parse
from specc.synth import solve

ROOT = pathlib.Path(__file__).resolve().parent.parent
HSR = ROOT / "examples" / "hsr_delivery.gr1"


def hsr_family(quick: bool) -> list[tuple[str, dict[str, int]]]:
    """(label, -D overrides) for the HSR family: positions 0..N and backlog resolution.

    Resolution s multiplies every backlog constant by s (BL_MAX = 30 s, one unit
    = 3.3/s %), so the same behaviour is modelled with finer backlog steps.
    """
    rows = []
    for n in ((4, 6) if quick else (4, 5, 6, 8, 12, 16)):
        rows.append((f"hsr N={n}", {"N": n}))
    base = {"BL_MAX": 30, "BL_SAFE": 26, "DELTA": 15, "V1_MAX": 2, "V2_MAX": 5,
            "BL_INIT_LO": 9, "BL_INIT_HI": 26}
    for s in ((2,) if quick else (2, 4, 8)):
        rows.append((f"hsr backlog x{s}", {k: v * s for k, v in base.items()}))
    return rows


def measure(text: str, name: str, defines: dict, backend: str, repeat: int) -> dict:
    best: dict[str, float] = {}
    out: dict = {}
    for _ in range(repeat):
        t0 = time.perf_counter()
        spec = parse(text, name)
        t1 = time.perf_counter()
        game = compile_spec(spec, defines=defines, backend=backend)
        t2 = time.perf_counter()
        sol = solve(game)
        t3 = time.perf_counter()
        # the baseline gets a fresh manager: a second solve in the same one would profit
        # from the variable order CUDD found during the first
        other = compile_spec(spec, defines=defines, backend=backend, check_ranges=False)
        t4 = time.perf_counter()
        base = solve(other, engine="baseline", partitioned=False, recycle=False,
                     skip_trivial=False)
        t5 = time.perf_counter()
        if base.realizable != sol.realizable:
            raise SystemExit(f"{name}: baseline and default fixpoints disagree")
        for k, v in (("parse", t1 - t0), ("compile", t2 - t1), ("fixpoint", t3 - t2),
                     ("baseline", t5 - t4)):
            best[k] = min(best.get(k, v), v)
        shape = game.shape()
        out = {"bits": shape["env"]["bits"] + shape["sys"]["bits"],
               "realizable": sol.realizable, "rounds": sol.z_rounds,
               "nodes": game.bdd.node_count()}
    out.update(best)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backend", default="cudd")
    ap.add_argument("--quick", action="store_true", help="fewer, smaller rows")
    args = ap.parse_args(argv)
    rows = [(p.name, p, {}) for p in sorted((ROOT / "examples").glob("*.gr1"))]
    if HSR.exists():
        rows += [(label, HSR, d) for label, d in hsr_family(args.quick)]
    head = (f"{'spec':<24} {'bits':>5} {'verdict':>8} {'Z':>3} {'parse':>8} {'compile':>8} "
            f"{'fixpoint':>9} {'baseline':>9} {'speedup':>8}")
    print(f"specc check phases, backend {args.backend}, best of {args.repeat} (seconds)")
    print(head)
    print("-" * len(head))
    for label, path, defines in rows:
        try:
            r = measure(path.read_text(), str(path), defines, args.backend, args.repeat)
        except SpeccError as e:
            print(f"{label:<24} error: {e}")
            continue
        verdict = "real" if r["realizable"] else "unreal"
        speed = r["baseline"] / r["fixpoint"] if r["fixpoint"] > 0 else float("nan")
        print(f"{label:<24} {r['bits']:>5} {verdict:>8} {r['rounds']:>3} {r['parse']:>8.4f} "
              f"{r['compile']:>8.4f} {r['fixpoint']:>9.4f} {r['baseline']:>9.4f} {speed:>7.2f}x")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
