"""The gr1experiments families, specc's default engine beside its baseline (and Slugs), in one run.

    python bench/gr1.py [--instances synt15_10,genbuf_20,...] [--timeout S] [--no-baseline]
                        [--json FILE]

Each instance of `tests/corpus/gr1experiments/` named (default: `DEFAULT`) is
checked as a whole process, `python3 -m specc check FILE --no-deadlock-check
--json`, once with the default engine and once with `--engine baseline` (the
engine before the gr1x techniques of issue 13: `synth/gr1.py`, `ENGINES`), and,
when a `slugs` binary is on PATH or `SLUGS=/path/to/slugs` is set, with Slugs
(`slugs FILE`).  Printed per instance and configuration: the wall time of the
process, specc's fixpoint time and rounds of Z, and the peak resident memory of
the process (its own `ru_maxrss`, from `os.wait4`: RUSAGE_CHILDREN would give
the largest of all children so far).  A process past `--timeout` is killed and
shown as `> S`.  Never part of the tests: timings depend on the machine.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
GR1X = ROOT / "tests" / "corpus" / "gr1experiments"
DEFAULT = ("synt15_10", "synt15_20", "synt15_40", "genbuf_10", "genbuf_20", "genbuf_30",
           "jcss12_3", "jcss12_4", "jcss12_5")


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


def specc(path: pathlib.Path, engine: str, timeout: float) -> dict:
    r = run([sys.executable, "-m", "specc", "check", str(path), "--no-deadlock-check", "--json",
             "--engine", engine], timeout)
    try:
        info = json.loads(r["out"].strip().splitlines()[-1])
    except (ValueError, IndexError):
        info = {}
    r["fixpoint"] = info.get("timings_s", {}).get("fixpoint")
    r["rounds"] = info.get("z_rounds")
    r["verdict"] = {True: "real", False: "unreal"}.get(info.get("realizable"), "?")
    del r["out"]
    return r


def slugs_binary() -> str | None:
    return os.environ.get("SLUGS") or shutil.which("slugs")


def slugs(binary: str, path: pathlib.Path, timeout: float) -> dict:
    r = run([binary, str(path)], timeout, merge=True)
    # Slugs says "RESULT: Specification is (un)realizable."
    r["verdict"] = "unreal" if "unrealizable" in r["out"].lower() else "real"
    del r["out"]
    return r


def _cell(r: dict | None, timeout: float) -> str:
    if r is None:
        return f"{'-':>9} {'':>9}"
    t = f"> {timeout:.0f}" if r["timeout"] else f"{r['wall']:.2f}"
    return f"{t:>9} {r['rss_mib']:>7.0f}Mi"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", default=",".join(DEFAULT),
                    help="comma-separated instance names (default: %(default)s)")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per process")
    ap.add_argument("--no-baseline", dest="baseline", action="store_false",
                    help="run the default engine only")
    ap.add_argument("--json", default=None, metavar="FILE", help="also write the rows as JSON")
    args = ap.parse_args(argv)
    binary = slugs_binary()
    rows = []
    print(f"{'instance':<11} {'default s':>9} {'peak':>9} {'fixp s':>7} {'Z':>3}   "
          f"{'baseline s':>9} {'peak':>9} {'fixp s':>7} {'Z':>3}  {'speed-up':>8}   "
          f"{'Slugs s':>9} {'peak':>9}")
    for name in args.instances.split(","):
        family = name.split("_")[0]
        path = GR1X / family / f"{name}.slugsin"
        if not path.exists():
            print(f"{name:<11} (no such instance)")
            continue
        new = specc(path, "default", args.timeout)
        old = specc(path, "baseline", args.timeout) if args.baseline else None
        sl = slugs(binary, path, args.timeout) if binary else None
        fix = lambda r: f"{r['fixpoint']:>7.2f} {r['rounds']:>3}" if r and r.get(  # noqa: E731
            "fixpoint") is not None else f"{'-':>7} {'-':>3}"
        ratio = (f"{old['wall'] / new['wall']:>7.1f}x" if old and not new["timeout"]
                 and not old["timeout"] else f"{'-':>8}")
        if old and not (new["timeout"] or old["timeout"]) and old["verdict"] != new["verdict"]:
            ratio += " !verdicts differ"
        print(f"{name:<11} {_cell(new, args.timeout)} {fix(new)}   {_cell(old, args.timeout)} "
              f"{fix(old)}  {ratio}   {_cell(sl, args.timeout)}", flush=True)
        rows.append({"instance": name, "default": new, "baseline": old, "slugs": sl})
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
