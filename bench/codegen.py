"""Time extraction, verification and code generation; time the generated controllers' steps.

    python bench/codegen.py [--quick] [--repeat K] [--calls N]

Rows: every example in examples/*.gr1, then the HSR work-delivery family
(examples/hsr_delivery.gr1 with -D overrides: more positions, finer backlog).
Unrealizable rows are skipped with a note.

Phases per row (seconds, best of K): `solve` (the fixpoint), `extract` (the
symbolic strategy and its explicit machine), `min` (minimisation), `verify`
(`verify_machine` on the minimised machine, the one `specc synth` writes), and
`emit` (the Python and C text of the explicit form from the minimised machine,
and of the symbolic form).

Step latency (ns per call, best of K) over one pre-recorded legal input trace
(seeded RNG; inputs after which the environment still has a legal move are
preferred, as in tests/test_codegen.py; a dead end starts a new episode with a
reset, so a few calls are resets):

  slugs-dict  the baseline: the Slugs JSON strategy (`to_slugs_json` of the
              explicit machine, the layout of `slugs --explicitStrategy
              --jsonOutput`) read with `json.loads` into a dict
              (node id, input bits) -> successor id; a step encodes the inputs
              into Slugs bits, looks the successor up and returns its outputs
              (decoded once at load time).  This is what the thesis did.
  py-expl, py-sym   the generated Python controller (`Controller().step`)
  c-expl, c-sym     the generated C (`gcc -O2`) driven by a C loop over the same
                    trace (a driver generated into a temporary directory), so no
                    FFI overhead is measured
  c-ctypes          the explicit C through ctypes (`-shared -fPIC`), per call,
                    with pre-built argument structs: mostly ctypes' own cost

Every controller runs the whole trace and must agree with the generated
Python on a checksum of the outputs.  Ratios are baseline / specc (higher:
specc faster).  No target is enforced; the two aims of issue 4 are answered
at the end.
"""
from __future__ import annotations

import argparse
import ctypes
import json
import pathlib
import random
import shutil
import subprocess
import sys
import tempfile
import time

from specc.compiler import compile_text
from specc.codegen import c_fields, generate
from specc.codegen.slugs_json import to_slugs_json
from specc.synth import solve
from specc.synth.interpret import InterpretedController
from specc.synth.minimize import minimize
from specc.synth.strategy import explicit, extract
from specc.synth.verify import verify_machine

ROOT = pathlib.Path(__file__).resolve().parent.parent
HSR = ROOT / "examples" / "hsr_delivery.gr1"
GCC = shutil.which("gcc")
# Slugs' `--explicitStrategy` time on the author's HSR file: not recorded in
# tests/corpus/slugs (verdicts.tsv has only the realizability check time)
SLUGS_EXPLICIT_S: float | None = None


def rows(quick: bool) -> list[tuple[str, pathlib.Path, dict]]:
    out = [(p.stem, p, {}) for p in sorted((ROOT / "examples").glob("*.gr1"))]
    base = {"BL_MAX": 30, "BL_SAFE": 26, "DELTA": 15, "V1_MAX": 2, "V2_MAX": 5,
            "BL_INIT_LO": 9, "BL_INIT_HI": 26}
    fam = [("hsr N=5", {"N": 5})]
    if not quick:  # the backlog x2 row alone takes about a minute per repetition
        fam += [("hsr N=6", {"N": 6}), ("hsr backlog x2", {k: v * 2 for k, v in base.items()})]
    return out + [(label, HSR, d) for label, d in fam]


# ---- traces ----------------------------------------------------------------------------

def record_trace(game, machine, calls: int, seed: int, episode: int = 500):
    """[(is_reset, inputs)] with `calls` entries: legal, live inputs where possible."""
    ctl = InterpretedController(machine, game=game)
    names = [e["name"] for e in ctl.schema["inputs"]]
    rng = random.Random(seed)

    def key(d):
        return tuple(d[n] for n in names)

    live_init = {key(s.values) for s, ts in zip(machine.states, machine.transitions)
                 if s.initial and ts}
    starts = ctl.initial_inputs()
    if not starts:
        return []
    starts = [x for x in starts if key(x) in live_init] or starts
    trace: list[tuple[bool, dict]] = []
    while len(trace) < calls:
        x = rng.choice(starts)
        ctl.reset(x)
        trace.append((True, x))
        for _ in range(episode):
            if len(trace) >= calls:
                break
            legal = ctl.legal_inputs()
            if not legal:
                break
            node = ctl.node
            alive = {key(machine.states[s].values) for s in machine.successors(node)
                     if machine.transitions[s]}
            x = rng.choice([d for d in legal if key(d) in alive] or legal)
            ctl.step(x)
            trace.append((False, x))
    return trace


def checksum(outs: list[dict], schema) -> int:
    """Sum over calls and output fields of (value code) * (field number + 1), mod 2^32."""
    total = 0
    for out in outs:
        for k, e in enumerate(schema["outputs"]):
            v = out[e["name"]]
            if e["type"] == "enum":
                v = e["values"].index(v)
            total += int(v) * (k + 1)
    return total & 0xFFFFFFFF


# ---- the baseline: the Slugs JSON with a dict look-up ------------------------------------

class SlugsDict:
    """Run a Slugs JSON strategy: (node, input bits) -> successor, in a dict."""

    def __init__(self, text: str, schema: dict):
        doc = json.loads(text)
        names = doc["variables"]
        pos = {n: i for i, n in enumerate(names)}

        def var_bits(e):  # (position of each bit, least significant first), offset
            if e["type"] == "bool":
                return [pos[e["name"]]], 0
            bits = [i for i, n in enumerate(names) if n.split("@")[0] == e["name"] and "@" in n]
            bits.sort(key=lambda i: int(names[i].split("@")[1].split(".")[0]))
            return bits, e.get("lo", 0)

        self.enc = []  # per input: (name, kind, nbits, lo, values)
        in_pos = []
        for e in schema["inputs"]:
            bits, lo = var_bits(e)
            in_pos += bits
            self.enc.append((e["name"], e["type"], len(bits), lo, e.get("values")))
        dec = []
        for e in schema["outputs"]:
            bits, lo = var_bits(e)
            dec.append((e["name"], e["type"], bits, lo, e.get("values")))
        nodes = doc["nodes"]
        self.outputs: dict[int, dict] = {}
        keys: dict[int, tuple] = {}
        for sid, nd in nodes.items():
            n = int(sid)
            st = nd["state"]
            keys[n] = tuple(st[i] for i in in_pos)
            out = {}
            for name, kind, bits, lo, values in dec:
                code = sum(st[b] << j for j, b in enumerate(bits))
                out[name] = bool(code) if kind == "bool" else \
                    values[code] if kind == "enum" else lo + code
            self.outputs[n] = out
        self.table: dict[tuple, int] = {}
        for sid, nd in nodes.items():
            n = int(sid)
            for s in nd["trans"]:  # the successor whose input bits match
                self.table.setdefault((n, keys[s]), s)
        self.init: dict[tuple, int] = {}
        for n in doc["specc"]["initial"]:
            self.init.setdefault(keys[n], n)
        self.node = None

    def bits(self, x: dict) -> tuple:
        out = []
        for name, kind, nbits, lo, values in self.enc:
            v = x[name]
            if kind == "bool":
                out.append(1 if v else 0)
            else:
                code = values.index(v) if kind == "enum" else v - lo
                out.extend((code >> j) & 1 for j in range(nbits))
        return tuple(out)

    def reset(self, x: dict) -> dict:
        self.node = self.init[self.bits(x)]
        return dict(self.outputs[self.node])

    def step(self, x: dict) -> dict:
        self.node = self.table[(self.node, self.bits(x))]
        return dict(self.outputs[self.node])


def time_python(make, trace, repeat: int) -> tuple[float, int, list]:
    """(best ns per call, checksum input: outputs of the first pass)."""
    best = float("inf")
    outs = None
    for _ in range(repeat):
        ctl = make()
        reset, step = ctl.reset, ctl.step
        got = []
        app = got.append
        t0 = time.perf_counter()
        for is_reset, x in trace:
            app(reset(x) if is_reset else step(x))
        dt = time.perf_counter() - t0
        best = min(best, dt)
        outs = outs or got
    return best / len(trace) * 1e9, outs


# ---- C ---------------------------------------------------------------------------------

def _c_value(f, v) -> str:
    if f.kind == "enum":
        return str(f.entry["values"].index(v))
    return "1" if v is True else "0" if v is False else str(int(v))


def c_driver(prefix: str, base: str, fields_in, fields_out, trace, passes: int, repeat: int) -> str:
    P = prefix.upper()
    rows = ",\n".join("{" + ", ".join(f".{f.field} = {_c_value(f, x[f.name])}" for f in fields_in)
                      + "}" if fields_in else "{0}" for _, x in trace)
    flags = ", ".join("1" if r else "0" for r, _ in trace)
    csum = " + ".join(f"(uint32_t)out.{f.field} * {k + 1}u" for k, f in enumerate(fields_out)) \
        or "0u"
    return f"""#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <time.h>
#include "{base}.h"
static const {prefix}_inputs_t trace[] = {{
{rows}
}};
static const unsigned char is_reset[] = {{{flags}}};
#define N (sizeof trace / sizeof trace[0])
static double now(void) {{
    struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}}
int main(void) {{
    {prefix}_state_t st;
    {prefix}_outputs_t out;
    uint32_t sum = 0, first = 0;
    double best = 1e30;
    for (int r = 0; r < {repeat}; r++) {{
        double t0 = now();
        for (int p = 0; p < {passes}; p++) {{
            for (size_t i = 0; i < N; i++) {{
                int rc = is_reset[i] ? {prefix}_reset(&st, &trace[i], &out)
                                     : {prefix}_step(&st, &trace[i], &out);
                if (rc != {P}_OK) {{ fprintf(stderr, "call %zu: status %d\\n", i, rc); return 3; }}
                sum += {csum};
            }}
            if (r == 0 && p == 0) first = sum;
        }}
        double dt = now() - t0;
        if (dt < best) best = dt;
    }}
    printf("%.3f %u %u\\n", best / ((double)N * {passes}) * 1e9, (unsigned)first, (unsigned)sum);
    return 0;
}}
"""


def gcc(args: list[str]) -> None:
    r = subprocess.run([GCC, "-std=c99", "-O2", *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("gcc failed:\n" + r.stderr[-2000:])


def time_c(files: dict, prefix: str, schema: dict, trace, where: pathlib.Path, calls: int,
           repeat: int) -> tuple[float, int]:
    base = f"ctl_{prefix}"
    (where / f"{base}.h").write_text(files[".h"])
    (where / f"{base}.c").write_text(files[".c"])
    fin, fout = c_fields(schema, prefix)
    passes = max(1, calls // len(trace))
    (where / f"drv_{prefix}.c").write_text(c_driver(prefix, base, fin, fout, trace, passes, repeat))
    exe = where / f"drv_{prefix}"
    gcc([f"-I{where}", str(where / f"drv_{prefix}.c"), str(where / f"{base}.c"), "-o", str(exe)])
    r = subprocess.run([str(exe)], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"driver failed: {r.stderr}")
    ns, first, _ = r.stdout.split()
    return float(ns), int(first)


_CTYPES = {"bool": ctypes.c_bool, "int8_t": ctypes.c_int8, "int16_t": ctypes.c_int16,
           "int32_t": ctypes.c_int32}


def time_ctypes(files: dict, prefix: str, schema: dict, trace, where: pathlib.Path,
                repeat: int) -> float:
    base = f"ctl_{prefix}"
    (where / f"{base}.h").write_text(files[".h"])
    (where / f"{base}.c").write_text(files[".c"])
    so = where / f"lib{prefix}.so"
    gcc(["-shared", "-fPIC", str(where / f"{base}.c"), "-o", str(so)])
    lib = ctypes.CDLL(str(so))
    fin, fout = c_fields(schema, prefix)

    def struct(fields):
        layout = [(f.field, _CTYPES.get(f.ctype, ctypes.c_int)) for f in fields] or \
            [("unused", ctypes.c_char)]
        return type("S", (ctypes.Structure,), {"_fields_": layout})

    In, Out = struct(fin), struct(fout)
    args = []
    for _, x in trace:
        s = In()
        for f in fin:
            v = x[f.name]
            setattr(s, f.field, f.entry["values"].index(v) if f.kind == "enum" else v)
        args.append(ctypes.byref(s))
        args.append(s)  # keep alive
    refs = args[0::2]
    reset, step = getattr(lib, f"{prefix}_reset"), getattr(lib, f"{prefix}_step")
    for fn in (reset, step):
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_void_p] * 3
    buf = ctypes.create_string_buffer(4096)
    y = ctypes.byref(Out())
    calls = [(reset if r else step, a) for (r, _), a in zip(trace, refs)]
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for fn, a in calls:
            if fn(buf, a, y):
                raise RuntimeError("ctypes call refused a legal input")
        best = min(best, time.perf_counter() - t0)
    return best / len(trace) * 1e9


# ---- one row ---------------------------------------------------------------------------

def measure(label: str, path: pathlib.Path, defines: dict, args, where: pathlib.Path) -> dict:
    text = path.read_text()
    ph: dict[str, float] = {}

    def best(k, dt):
        ph[k] = min(ph.get(k, float("inf")), dt)

    for _ in range(args.repeat):
        game = compile_text(text, str(path), defines=defines)
        t0 = time.perf_counter()
        sol = solve(game)
        t1 = time.perf_counter()
        best("solve", t1 - t0)
        if not sol.realizable:
            return {"label": label, "skip": "unrealizable", **ph}
        strat = extract(game, sol, seed=0)
        machine = explicit(strat)
        t2 = time.perf_counter()
        mini = minimize(machine, hide_monitors=True)
        t3 = time.perf_counter()
        ver = verify_machine(game, mini)
        t4 = time.perf_counter()
        if not ver.passed:
            raise RuntimeError(f"{label}: verification failed:\n{ver.report()}")
        gen = {}
        for form, m in (("explicit", mini), ("symbolic", None)):
            for target in ("python", "c"):
                pre = f"{'e' if form == 'explicit' else 's'}{target[0]}"
                gen[form, target] = generate(strat, target, form=form, machine=m, prefix=pre,
                                             base=f"ctl_{pre}")
        t5 = time.perf_counter()
        best("extract", t2 - t1)
        best("min", t3 - t2)
        best("verify", t4 - t3)
        best("emit", t5 - t4)
    row = {"label": label, **ph, "states": machine.size.states,
           "min_states": mini.size.states}

    trace = record_trace(game, machine, args.calls, seed=1)
    if not trace:
        row["skip_lat"] = "no initial state"
        return row
    row["calls"] = len(trace)
    row["resets"] = sum(r for r, _ in trace)
    py = {}
    for form in ("explicit", "symbolic"):
        mod = {"__name__": f"gen_{form}"}
        exec(compile(gen[form, "python"].files[".py"], f"<gen_{form}>", "exec"), mod)
        py[form] = mod
    schema = py["explicit"]["SCHEMA"]
    slugs_text = to_slugs_json(machine, game)
    lat, sums = {}, {}
    lat["slugs-dict"], outs = time_python(lambda: SlugsDict(slugs_text, schema), trace,
                                          args.repeat)
    sums["slugs-dict"] = checksum(outs, schema)
    for form, key in (("explicit", "py-expl"), ("symbolic", "py-sym")):
        lat[key], outs = time_python(py[form]["Controller"], trace, args.repeat)
        sums[key] = checksum(outs, schema)
    if GCC:
        for form, key, pre in (("explicit", "c-expl", "ec"), ("symbolic", "c-sym", "sc")):
            lat[key], sums[key] = time_c(gen[form, "c"].files, pre, schema, trace, where,
                                         args.c_calls, args.repeat)
        lat["c-ctypes"] = time_ctypes(gen["explicit", "c"].files, "ec", schema, trace, where,
                                      args.repeat)
    ref = sums["py-expl"]
    bad = [k for k, v in sums.items() if v != ref]
    if bad:
        raise RuntimeError(f"{label}: outputs differ from the generated Python: {bad} {sums}")
    row["lat"] = lat
    return row


def fmt_s(x: float) -> str:
    return f"{x:.3f}" if x < 10 else f"{x:.1f}"


def fmt_ns(x: float) -> str:
    return f"{x:,.0f}" if x >= 100 else f"{x:.1f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only hsr N=5 of the family, one repetition, shorter traces")
    ap.add_argument("--repeat", type=int, default=None, help="best of K (default 3, quick 1)")
    ap.add_argument("--calls", type=int, default=None,
                    help="calls in the recorded trace (default 20000, quick 4000)")
    args = ap.parse_args(argv)
    if args.repeat is None:
        args.repeat = 1 if args.quick else 3
    if args.calls is None:
        args.calls = 4000 if args.quick else 20000
    args.c_calls = 2_000_000 if args.quick else 10_000_000  # C calls per timed repetition
    if GCC is None:
        print("gcc not found: the C columns are left out", file=sys.stderr)

    results = []
    with tempfile.TemporaryDirectory(prefix="specc-bench-") as tmp:
        for label, path, defines in rows(args.quick):
            where = pathlib.Path(tmp) / label.replace(" ", "_").replace("=", "")
            where.mkdir()
            t0 = time.perf_counter()
            r = measure(label, path, defines, args, where)
            r["wall"] = time.perf_counter() - t0
            results.append(r)
            print(f"  {label}: done in {r['wall']:.1f} s", file=sys.stderr)

    dstr = {label: " ".join(f"-D {k}={v}" for k, v in d.items()) for label, _, d in
            rows(args.quick)}
    print(f"# bench/codegen.py{' --quick' if args.quick else ''} --repeat {args.repeat}: "
          f"seconds, best of {args.repeat}")
    print()
    print("| spec | states (min) | solve | extract | min | verify | emit |")
    print("|---|---|---|---|---|---|---|")
    notes = []
    for r in results:
        if "skip" in r:
            print(f"| {r['label']} | {r['skip']}: skipped | {fmt_s(r['solve'])} | | | | |")
            notes.append(f"{r['label']} ({dstr[r['label']]}) is unrealizable: skipped")
            continue
        print(f"| {r['label']} | {r['states']:,} ({r['min_states']:,}) | {fmt_s(r['solve'])} | "
              f"{fmt_s(r['extract'])} | {fmt_s(r['min'])} | {fmt_s(r['verify'])} | "
              f"{fmt_s(r['emit'])} |")
    print()
    cols = ["slugs-dict", "py-expl", "py-sym"] + (["c-expl", "c-sym", "c-ctypes"] if GCC else [])
    print("Step latency, ns per call (ratio: slugs-dict / column)")
    print()
    print("| spec | calls (resets) | " + " | ".join(cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    for r in results:
        if "lat" not in r:
            continue
        lat = r["lat"]
        b = lat["slugs-dict"]
        cells = [fmt_ns(b)] + [f"{fmt_ns(lat[c])} ({b / lat[c]:.1f}x)" for c in cols[1:]]
        print(f"| {r['label']} | {r['calls']:,} ({r['resets']:,}) | " + " | ".join(cells) + " |")
    print()
    for label, _, d in rows(args.quick):
        if d:
            print(f"{label}: {dstr[label]}")
    for n in notes:
        print("note:", n)
    print()
    # the two aims of issue 4
    hsr = next((r for r in results if r["label"] == "hsr_delivery" and "lat" in r), None)
    if hsr and GCC:
        worst = max(r["lat"]["c-expl"] for r in results if "lat" in r)
        worst_sym = max(r["lat"]["c-sym"] for r in results if "lat" in r)
        print(f"aim 1, C step under 1 us: explicit C at most {fmt_ns(worst)} ns, symbolic C at "
              f"most {fmt_ns(worst_sym)} ns per call over these rows: "
              f"{'met' if max(worst, worst_sym) < 1000 else 'NOT met'}")
    if hsr:
        ext = hsr["solve"] + hsr["extract"]
        slugs = "n/a (not measured here)" if SLUGS_EXPLICIT_S is None else f"{SLUGS_EXPLICIT_S} s"
        print(f"aim 2, HSR extraction vs slugs --explicitStrategy: specc solve + extract "
              f"{ext:.3f} s (+ min {hsr['min']:.3f} s, verify {hsr['verify']:.3f} s, emit "
              f"{hsr['emit']:.3f} s); Slugs: {slugs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
