"""The gr1experiments families, specc's default engine beside its baseline (and Slugs), in one run.

    python bench/gr1.py [--instances synt15_10,genbuf_20,...] [--large] [--timeout S]
                        [--files PATH,...] [--baseline | --no-baseline] [--ablation]
                        [--switches NAME,...]
                        [--synth] [--json FILE]

Each instance of `tests/corpus/gr1experiments/` named (default: `DEFAULT`; with
`--large` also `LARGE`: synt15_64, genbuf_40/65/100, jcss12_10, minutes each), and
each file of `--files` (any input format: the slow Spectra specs, for instance), is
checked as a whole process, `python3 -m specc check FILE --no-deadlock-check
--json`, with the default engine and, with `--baseline` (the default;
`--no-baseline` leaves it out), with `--engine baseline` (the engine before the
techniques of issue 13: `synth/gr1.py`, `ENGINES`), and, when a `slugs` binary is
on PATH or `SLUGS=/path/to/slugs` is set, with Slugs (`slugs FILE`).

Printed per instance and configuration: the wall time of the process, its peak
resident memory (its own `ru_maxrss`, from `os.wait4`: RUSAGE_CHILDREN would give
the largest of all children so far), and from specc's JSON (`stats`,
`Solution.stats`) the fixpoint's time, rounds of Z, cpre calls, CUDD reorderings
during the fixpoint and the manager's peak of live BDD nodes.  A process past
`--timeout` is killed and shown as `> S`.

`--ablation` adds, per instance, the default engine with each of its switches
turned off in turn (`Engine` fields, or only those of `--switches`; one fresh
process each, solving in process: the CLI names whole configurations only), so
that each technique's gain shows in
the same run: the fixpoint's CPU time (less disturbed by a loaded machine than
wall time) and cpre calls.  Never part of the tests: timings depend on the machine;
say the load (printed in the header) beside every figure.

`--synth` adds, per instance, `specc synth FILE --emit python --form symbolic`
with the default engine (a whole process, as a user runs it): its wall time,
peak memory and the phases it prints (fixpoint, extract, verify, emit), so that
the cost of a verified controller shows beside the cost of the verdict.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
GR1X = ROOT / "tests" / "corpus" / "gr1experiments"
DEFAULT = ("synt15_10", "synt15_20", "synt15_40", "genbuf_10", "genbuf_20", "genbuf_30",
           "jcss12_3", "jcss12_4", "jcss12_5")
LARGE = ("synt15_64", "genbuf_40", "genbuf_65", "genbuf_100", "jcss12_10")


def run(cmd: list[str], timeout: float, merge: bool = False) -> dict:
    """Run `cmd`; its wall time, exit status, output (with `merge` standard error
    too), and peak memory (MiB)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT if merge else subprocess.DEVNULL, cwd=ROOT,
                            start_new_session=True)
    out = b""
    timed_out = False
    # poll with wait4: the child's own rusage (its peak RSS), which Popen.wait drops
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() - t0 > timeout:
            os.killpg(proc.pid, signal.SIGKILL)  # the session started for this child only
            pid, status, usage = os.wait4(proc.pid, 0)
            timed_out = True
            break
        time.sleep(0.02)
    wall = time.perf_counter() - t0
    if proc.stdout is not None:
        out = proc.stdout.read()
        proc.stdout.close()
    proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    return {"wall": wall, "code": proc.returncode, "timeout": timed_out,
            "out": out.decode(errors="replace"), "rss_mib": usage.ru_maxrss / 1024}


def _last_json(text: str) -> dict:
    try:
        return json.loads(text.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {}


def specc(path: pathlib.Path, engine: str, timeout: float) -> dict:
    r = run([sys.executable, "-m", "specc", "check", str(path), "--no-deadlock-check", "--json",
             "--engine", engine], timeout)
    info = _last_json(r.pop("out"))
    stats = info.get("stats") or {}
    r["fixpoint"] = info.get("timings_s", {}).get("fixpoint")
    r["rounds"] = info.get("z_rounds")
    r["verdict"] = {True: "real", False: "unreal"}.get(info.get("realizable"), "?")
    for k in ("cpre_calls", "reorderings", "peak_live_nodes"):
        r[k] = stats.get(k)
    return r


def synth(path: pathlib.Path, timeout: float) -> dict:
    """`specc synth --emit python --form symbolic` as a whole process; the phases from
    its "time" line (seconds by name)."""
    out = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / f"specc-bench-{os.getpid()}.py"
    try:
        r = run([sys.executable, "-m", "specc", "synth", str(path), "--emit", "python",
                 "--form", "symbolic", "-o", str(out)], timeout, merge=True)
    finally:
        out.unlink(missing_ok=True)
    m = re.search(r"^time\s+[\d.]+ s \(([^)]*)\)", r.pop("out"), re.M)
    r["phases"] = {k: float(v) for k, v in re.findall(r"(\w+) ([\d.]+)", m.group(1))} if m else {}
    return r


def slugs_binary() -> str | None:
    return os.environ.get("SLUGS") or shutil.which("slugs")


def slugs(binary: str, path: pathlib.Path, timeout: float) -> dict:
    r = run([binary, str(path)], timeout, merge=True)
    # Slugs says "RESULT: Specification is (un)realizable."
    r["verdict"] = "unreal" if "unrealizable" in r.pop("out").lower() else "real"
    return r


def _solve_one(path: str, off: str) -> None:
    """(`--one`, in a fresh process) the fixpoint of `path` with the default engine's
    switch `off` turned off ("" for none): one JSON line."""
    from specc.synth import pipeline
    from specc.synth.gr1 import resolve_engine, solve
    engine = resolve_engine("default", **({off: False} if off else {}))
    game = pipeline.load(path).game
    t = time.process_time()
    sol = solve(game, engine=engine, keep_iterates=False)
    print(json.dumps({"cpu": time.process_time() - t, "realizable": sol.realizable,
                      **sol.stats}))


def ablation(path: pathlib.Path, timeout: float,
             only: list[str] | None = None) -> list[tuple[str, dict]]:
    """The default engine, then with each switch that is on (of `only`, if given)
    turned off: (label, result)."""
    from specc.synth.gr1 import ENGINES
    on = [f.name for f in dataclasses.fields(ENGINES["default"])
          if f.name != "name" and getattr(ENGINES["default"], f.name) is True
          and (only is None or f.name in only)]
    rows = []
    for off in ["", *on]:
        r = run([sys.executable, __file__, "--one", str(path), off], timeout)
        r.update(_last_json(r.pop("out")))
        rows.append((f"-{off}" if off else "default", r))
    return rows


def _cell(r: dict | None, timeout: float) -> str:
    if r is None:
        return f"{'-':>8} {'':>7}"
    t = f"> {timeout:.0f}" if r["timeout"] else f"{r['wall']:.2f}"
    return f"{t:>8} {r['rss_mib']:>5.0f}Mi"


def _engine_cells(r: dict | None) -> str:
    """fixpoint s, Z rounds, cpre calls, reorderings, peak live nodes."""
    if r is None or r.get("fixpoint") is None:
        return f"{'-':>7} {'-':>3} {'-':>6} {'-':>4} {'-':>8}"
    return (f"{r['fixpoint']:>7.2f} {r['rounds']:>3} {r.get('cpre_calls') or '-':>6} "
            f"{r.get('reorderings', '-'):>4} {r.get('peak_live_nodes') or '-':>8}")


def main(argv: list[str] | None = None) -> int:
    if argv is None and len(sys.argv) == 4 and sys.argv[1] == "--one":
        _solve_one(sys.argv[2], sys.argv[3])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", default=",".join(DEFAULT),
                    help="comma-separated instance names (default: %(default)s)")
    ap.add_argument("--large", action="store_true",
                    help="also the large instances: " + ",".join(LARGE))
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per process")
    ap.add_argument("--baseline", action=argparse.BooleanOptionalAction, default=True,
                    help="also run `--engine baseline` (default: yes)")
    ap.add_argument("--ablation", action="store_true",
                    help="also the default engine with each switch off (fixpoint CPU time)")
    ap.add_argument("--switches", default="", metavar="NAME,...",
                    help="with --ablation, turn off only these switches (Engine fields)")
    ap.add_argument("--files", default="", metavar="PATH,...",
                    help="also these spec files (any input format), e.g. the slowest "
                    "Spectra specs of bench/corpus.py")
    ap.add_argument("--synth", action="store_true",
                    help="also `specc synth --form symbolic` (extract, verify, emit)")
    ap.add_argument("--json", default=None, metavar="FILE", help="also write the rows as JSON")
    args = ap.parse_args(argv)
    binary = slugs_binary()
    only = [n for n in args.switches.split(",") if n] or None
    if only:
        from specc.synth.gr1 import Engine
        unknown = set(only) - {f.name for f in dataclasses.fields(Engine)}
        if unknown:
            ap.error(f"unknown switch(es): {', '.join(sorted(unknown))}")
    names = [n for n in args.instances.split(",") if n] + (list(LARGE) if args.large else [])
    paths = {n: GR1X / n.split("_")[0] / f"{n}.slugsin" for n in names}
    for f in filter(None, args.files.split(",")):
        paths[pathlib.Path(f).stem] = pathlib.Path(f).resolve()
    width = max([11] + [len(n) for n in paths])
    load = os.getloadavg()
    print(f"# {os.cpu_count()} cores, load {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}; "
          f"Slugs: {binary or 'not found (SLUGS=...)'}")
    eng_head = f"{'fixp s':>7} {'Z':>3} {'cpre':>6} {'reo':>4} {'peak BDD':>8}"
    print(f"{'instance':<{width}} {'default':>8} {'RSS':>7} {eng_head}   "
          f"{'baseline':>8} {'RSS':>7} {eng_head}  {'speed-up':>8}   {'Slugs':>8} {'RSS':>7}")
    rows = []
    for name, path in paths.items():
        if not path.exists():
            print(f"{name:<{width}} (no such instance)")
            continue
        new = specc(path, "default", args.timeout)
        old = specc(path, "baseline", args.timeout) if args.baseline else None
        sl = slugs(binary, path, args.timeout) if binary else None
        ratio = (f"{old['wall'] / new['wall']:>7.1f}x" if old and not new["timeout"]
                 and not old["timeout"] else f"{'-':>8}")
        done = [r for r in (new, old, sl) if r and not r["timeout"]]
        if len({r["verdict"] for r in done}) > 1:
            ratio += " !verdicts differ"
        print(f"{name:<{width}} {_cell(new, args.timeout)} {_engine_cells(new)}   "
              f"{_cell(old, args.timeout)} {_engine_cells(old)}  {ratio}   "
              f"{_cell(sl, args.timeout)}", flush=True)
        row = {"instance": name, "default": new, "baseline": old, "slugs": sl}
        if args.synth:
            row["synth"] = sy = synth(path, args.timeout)
            ph = ", ".join(f"{k} {v:.2f}" for k, v in sy["phases"].items()
                           if k in ("fixpoint", "extract", "verify", "emit"))
            status = "" if sy["code"] == 0 or sy["timeout"] else f" exit {sy['code']}"
            print(f"    synth {_cell(sy, args.timeout)}{status}  ({ph})", flush=True)
        if args.ablation:
            row["ablation"] = {}
            for label, r in ablation(path, args.timeout, only):
                cpu = "> timeout" if r["timeout"] else f"{r.get('cpu', float('nan')):.2f} s CPU"
                print(f"    {label:<16} {cpu:>12}  {r.get('cpre_calls', '-'):>6} cpre  "
                      f"{r.get('reorderings', '-'):>4} reorderings  "
                      f"{r.get('peak_live_nodes', '-'):>8} peak nodes", flush=True)
                row["ablation"][label] = r
        rows.append(row)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
