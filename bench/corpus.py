"""Time `specc check` on every corpus file, beside Slugs' recorded times, and print a table.

    python bench/corpus.py [--timeout S] [--only REGEX]
                           [--families slugs,synt15,genbuf,jcss12,spectra]
                           [--init forall-exists] [--json FILE]

Rows: every spec of `tests/corpus/slugs/verdicts.tsv` (Slugs' time: its
`slugs_check_s` column, the wall time of `slugs FILE`; the structured compiler's
time is not in it) and every instance of `tests/corpus/gr1experiments/`
(Slugs' times: the table of its README, where it has one), and, in the spectra
family, every spec of `tests/corpus/spectra/verdicts.tsv` (no reference time: the
"Slugs" column shows the verdict the corpus states, `real`/`unreal`, and a row
whose verdict differs is marked `!`).  Each file is checked
in a fresh process (`python -m specc check FILE --json`: a fresh BDD manager, and a
timeout), and the phases specc reports are shown: parse (the importer), compile
(elaboration, classification, bit-blasting to BDDs), fixpoint (the GR(1) game),
and the total wall time of the process (which includes Python's start and
imports, about 0.4 s, as Slugs' wall time includes its own start).  The table
ends with the ten slowest files and the phase that dominates each.  No target
is enforced; figures are for the closing notes and docs.
"""
from __future__ import annotations

import argparse
import csv
import json
import pathlib
import re
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
SLUGS = ROOT / "tests" / "corpus" / "slugs"
GR1X = ROOT / "tests" / "corpus" / "gr1experiments"
SPECTRA = ROOT / "tests" / "corpus" / "spectra"
FAMILIES = ("slugs", "synt15", "genbuf", "jcss12", "spectra")
_SHORT = {"realizable": "real", "unrealizable": "unreal"}


def slugs_rows() -> list[dict]:
    path = SLUGS / "verdicts.tsv"
    if not path.exists():
        return []
    out = []
    with path.open(newline="", encoding="utf-8") as f:
        for r in csv.DictReader(f, delimiter="\t"):
            fmt = "slugsin" if r["path"].endswith(".txt") else None
            slugs_s = float(r["slugs_check_s"]) if r["slugs_verdict"] != "timeout" else None
            note = "Slugs: > 60 s (about 300 s without a limit)" if slugs_s is None else ""
            out.append({"family": "slugs", "name": r["path"], "path": SLUGS / r["path"],
                        "fmt": fmt, "slugs_s": slugs_s, "slugs_verdict": r["slugs_verdict"],
                        "note": note})
    return out


def readme_times() -> dict[str, float]:
    """Slugs' times from the gr1experiments README: `| synt15_2 / _4 | 0.16 / 0.41 s |`."""
    path = GR1X / "README.md"
    if not path.exists():
        return {}
    out: dict[str, float] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 2 or "/" not in cells[0]:
            continue
        names = [n.strip() for n in cells[0].split("/")]
        times = [re.sub(r"\(.*?\)", "", t).replace("s", "").strip() for t in cells[1].split("/")]
        m = re.match(r"([a-z0-9]+)_\d+$", names[0])
        if not m or len(names) != len(times):
            continue
        for n, t in zip(names, times):
            full = n if not n.startswith("_") else m.group(1) + n
            try:
                out[full] = float(t)
            except ValueError:
                pass
    return out


def spectra_rows() -> list[dict]:
    """The SYNTECH specs with their stated verdicts (the parametric AMBA has none)."""
    out = []
    with (SPECTRA / "verdicts.tsv").open(newline="", encoding="utf-8") as f:
        for r in csv.reader(f, delimiter="\t"):
            if len(r) < 2 or r[1] not in _SHORT:
                continue
            out.append({"family": "spectra", "name": r[0], "path": SPECTRA / r[0], "fmt": None,
                        "slugs_s": None, "slugs_verdict": r[1], "note": ""})
    return out


def gr1x_rows(families) -> list[dict]:
    times = readme_times()
    out = []
    for fam in families:
        if fam in ("slugs", "spectra"):
            continue
        files = sorted((GR1X / fam).glob("*.slugsin"),
                       key=lambda p: int(re.search(r"_(\d+)\.", p.name).group(1)))
        for p in files:
            out.append({"family": fam, "name": p.stem, "path": p, "fmt": None,
                        "slugs_s": times.get(p.stem), "slugs_verdict": "realizable", "note": ""})
    return out


def run(row: dict, init: str, timeout: float) -> dict:
    # like for like with Slugs, which decides realizability only: no deadlock check
    cmd = [sys.executable, "-m", "specc", "check", str(row["path"]), "--json", "--init", init,
           "--no-deadlock-check"]
    if row["fmt"]:
        cmd += ["--from", row["fmt"]]
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "wall": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    try:
        out = json.loads(p.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {"status": f"exit {p.returncode}", "wall": wall}
    if "error" in out:
        return {"status": out["error"]["kind"], "wall": wall}
    t = out["timings_s"]
    shape = out["shape"]
    return {"status": "real" if out["realizable"] else "unreal", "wall": wall,
            "parse": t["parse"], "compile": t["compile"], "fixpoint": t["fixpoint"],
            "total": t["parse"] + t["compile"] + t["fixpoint"],
            "bits": f"{shape['env']['bits']}/{shape['sys']['bits']}", "rounds": out["z_rounds"],
            "vacuous": bool(out.get("vacuous"))}


def profile(row: dict, init: str) -> str:
    """One in-process run with the compiler's phase timings and CUDD's statistics."""
    import warnings

    from specc.compiler import compile_spec
    from specc.lang.formats import format_for, parse_as
    from specc.synth import solve

    path = row["path"]
    fmt = row["fmt"] or format_for(str(path))
    t0 = time.perf_counter()
    spec = parse_as(fmt, path.read_text(encoding="utf-8"), str(path))
    t1 = time.perf_counter()
    game = compile_spec(spec, check_ranges=False)
    t2 = time.perf_counter()
    sol = solve(game, init=init, early_stop=True)
    t3 = time.perf_counter()
    with warnings.catch_warnings():  # dd warns that a key of the dict changed unit in 0.5.7
        warnings.simplefilter("ignore")
        st = game.bdd.bdd.statistics() if hasattr(game.bdd.bdd, "statistics") else {}
    reorder = st.get("reordering_time", float("nan"))
    return (f"parse {t1 - t0:.2f}, elaborate {game.timings.get('elaborate', 0):.2f}, "
            f"bit-blast {game.timings.get('bitblast', 0):.2f} (no range check), fixpoint "
            f"{t3 - t2:.2f}: {sol.z_rounds} rounds of Z, {sol.stats.get('cpre_calls')} cpre "
            f"calls ({(t3 - t2) / max(sol.stats.get('cpre_calls') or 1, 1) * 1000:.1f} ms each), "
            f"{len(game.sys_justice)} sys / {len(game.env_justice)} env goals; CUDD reordering "
            f"{reorder:.2f} s in {st.get('n_reorderings', '?')} runs, peak "
            f"{st.get('peak_nodes', '?')} nodes")


def _f(x, width=8, digits=2) -> str:
    return f"{x:>{width}.{digits}f}" if isinstance(x, (int, float)) else f"{'-':>{width}}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per file (300)")
    ap.add_argument("--only", default=None, help="only files whose name matches REGEX")
    ap.add_argument("--families", default=",".join(FAMILIES),
                    help="comma-separated: " + ", ".join(FAMILIES))
    ap.add_argument("--init", default="forall-exists")
    ap.add_argument("--json", default=None, metavar="FILE", help="also write the rows as JSON")
    ap.add_argument("--profile", action="store_true",
                    help="re-run the slowest ten in this process and break the time down: "
                    "elaboration and bit-blasting, cpre calls, CUDD's reordering and peak nodes")
    args = ap.parse_args(argv)
    fams = [f.strip() for f in args.families.split(",") if f.strip()]
    rows = (slugs_rows() if "slugs" in fams else []) + gr1x_rows(fams) + (
        spectra_rows() if "spectra" in fams else [])
    if args.only:
        rows = [r for r in rows if re.search(args.only, r["name"])]
    width = max([len(r["name"]) for r in rows] + [20])
    head = (f"{'file':<{width}} {'bits':>7} {'verdict':>8} {'Z':>3} {'parse':>8} {'compile':>8} "
            f"{'fixpoint':>9} {'total':>8} {'wall':>8} {'Slugs':>8} {'x Slugs':>8}")
    print(f"specc check --init {args.init}, one fresh process per file, timeout "
          f"{args.timeout:g} s (seconds; total = parse + compile + fixpoint, wall = the "
          "process, with Python's start and imports; Slugs: its recorded wall time; "
          "x Slugs = total / Slugs)")
    print(head)
    print("-" * len(head))
    done = []
    for r in rows:
        res = run(r, args.init, args.timeout)
        r.update(res)
        done.append(r)
        ratio = (res["total"] / r["slugs_s"]) if r["slugs_s"] and res["status"] in (
            "real", "unreal") else None
        verdict = res["status"] + ("*" if res.get("vacuous") else "")
        if r["family"] == "spectra" and res["status"] in ("real", "unreal") and \
                res["status"] != _SHORT[r["slugs_verdict"]]:
            verdict += "!"  # disagrees with the verdict the corpus states
        print(f"{r['name']:<{width}} {res.get('bits', '-'):>7} {verdict:>8} "
              f"{res.get('rounds', '-'):>3} {_f(res.get('parse'))} {_f(res.get('compile'))} "
              f"{_f(res.get('fixpoint'), 9)} {_f(res.get('total'))} {_f(res['wall'])} "
              + (f"{_SHORT[r['slugs_verdict']]:>8} {'':>8}" if r["family"] == "spectra" else
                 f"{_f(r['slugs_s'])} {_f(ratio, 8, 1)}")
              + (f"  {r['note']}" if r["note"] else ""))
        sys.stdout.flush()
    print("\n(* realizable only vacuously, or with dead initial states: see the warning of "
          "`specc check`; ! not the verdict the corpus states)")
    late = [r for r in done if r["status"] == "timeout"]
    if late:
        print(f"\ntimed out after {args.timeout:g} s: " + ", ".join(r["name"] for r in late))
    ranked = sorted((r for r in done if "total" in r), key=lambda r: -r["total"])[:10]
    print("\nslowest ten that finished (where the time goes):")
    for r in ranked:
        phases = {k: r.get(k) for k in ("parse", "compile", "fixpoint")}
        top = max(phases, key=lambda k: phases[k])
        share = 100 * phases[top] / max(r["total"], 1e-9)
        line = (f"  {r['name']}: {r['total']:.2f} s, {top} {share:.0f}% ("
                + ", ".join(f"{k} {v:.2f}" for k, v in phases.items()) + ")"
                + (f"; Slugs {r['slugs_s']:g} s" if r["slugs_s"] else ""))
        if args.profile:
            line += "\n      " + profile(r, args.init)
        print(line)
        sys.stdout.flush()
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump([{k: (str(v) if isinstance(v, pathlib.Path) else v) for k, v in r.items()}
                       for r in done], f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
