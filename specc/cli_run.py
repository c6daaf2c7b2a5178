"""`specc run` and `specc replay`: a synthesized controller against a plant, and a
recorded run re-checked against a controller.

    specc run SPEC --plant hsr-sim|sea-hop|random|counter [--minutes M | --steps K] [--seed S]
              [--controller-form interpreted|python|c] [--policy stop|hold|recover]
              [--obstacle-rate R] [--breaks SPEC] [--backlog PCT] [--trace OUT.jsonl]
              [--plot OUT.png] [--json] [-D ...] [--init ...]
    specc replay TRACE [--spec SPEC] [--controller-form ...]

Exit status of `run`: 0 the run completed without a guarantee violation (assumption
violations are reported, and handled by the policy), 1 a guarantee was violated
(or the run stopped), 2 bad input, 3 internal error.  `replay`: 0 the controller
reproduces every step of the trace, 1 it diverges (the first divergence is
printed), 2 bad input.  Reference: docs/runtime.md, docs/cli.md.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import random
import sys
import time
from typing import IO, Any, Mapping, cast

from specc.lang import SpeccUsageError
from specc.lang.quoting import printable
from specc.synth import DEFAULT_INIT, InitSemantics  # loaded by specc.cli already

__all__ = ["add_parser", "run_command", "replay_command", "PLANTS", "RandomPlant"]

PLANTS = ("hsr-sim", "sea-hop", "random", "counter")
# specc.runtime.POLICIES, written out: importing the runtime for the parser's choices
# loaded the HSR simulation and its plotting for every command, `check` included
# (start-up, issue 13); tests/test_startup.py checks that the two agree
POLICIES = ("stop", "hold", "recover")


def add_parser(sub, common_options, parser_class) -> None:
    from specc.cli import examples
    from specc.controllers import CONTROLLER_FORMS

    r = sub.add_parser("run", help="run a synthesized controller against a plant (simulated "
                       "HSR work cell, SEA hop, random environment)",
                       **examples("specc run examples/hsr_delivery.gr1 --plant hsr-sim "
                                  "--breaks 40%:180 --plot shift.png",
                                  "specc run examples/hsr_delivery.gr1 --plant hsr-sim "
                                  "--trace shift.jsonl --json",
                                  "specc run examples/arbiter.gr1 --plant random --steps 1000 "
                                  "--controller-form c"))
    common_options(r)
    r._parser_class = parser_class
    r.add_argument("--plant", required=True, choices=PLANTS,
                   help="the plant adapter: " + ", ".join(PLANTS))
    r.add_argument("--minutes", type=float, default=None,
                   help="plant time to run, in minutes (default 30 for hsr-sim)")
    r.add_argument("--steps", type=int, default=None, help="controller steps to run at most")
    r.add_argument("--seed", type=int, default=0, help="the plant's random seed (default 0)")
    r.add_argument("--controller-form", default="python", choices=CONTROLLER_FORMS,
                   help="which controller runs: the interpreted strategy, the generated "
                   "Python module or the generated C code (default python)")
    r.add_argument("--controller", default=None, metavar="MODULE:NAME",
                   help="run this controller (a module or .py file and a class, factory or "
                   "object with reset and step, as for `specc test`) instead of the "
                   "synthesized one; needed with --plant counter (the environment's winning "
                   "strategy of an unrealizable spec)")
    r.add_argument("--policy", default="hold", choices=POLICIES,
                   help="after an assumption violation: stop, hold (keep the outputs, wait "
                   "for a legal input) or recover (resume from a winning state); default hold")
    r.add_argument("--obstacle-rate", type=float, default=0.0, metavar="R",
                   help="hsr-sim: the fraction of steps in which a person breaks the obstacle "
                   "assumptions (robustness mode; default 0: they are kept)")
    r.add_argument("--people-rate", type=float, default=None, metavar="P",
                   help="hsr-sim: how often a person steps into a free corridor position")
    r.add_argument("--breaks", default="", metavar="SPEC",
                   help="hsr-sim: worker breaks, e.g. 40%%:180 (3 minutes when the backlog "
                   "first reaches 40 %%) or t=600:180; comma-separated")
    r.add_argument("--backlog", type=float, default=None, metavar="PCT",
                   help="hsr-sim: the initial backlog in %% (default: the spec's lowest "
                   "initial backlog)")
    r.add_argument("--trace", default=None, metavar="OUT.jsonl", help="write the trace (JSONL)")
    r.add_argument("--plot", default=None, metavar="OUT.png", help="hsr-sim: draw the run")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(run=run_command)

    p = sub.add_parser("replay", help="re-run a trace through a controller; report the first "
                       "divergence",
                       **examples("specc replay shift.jsonl",
                                  "specc replay shift.jsonl --controller-form c",
                                  "specc replay old.jsonl --spec examples/hsr_delivery.gr1 "
                                  "--json"))
    p._parser_class = parser_class
    p.add_argument("trace", metavar="TRACE", help="a trace written by specc run --trace")
    p.add_argument("--spec", default=None, help="the spec (default: the one named in the trace)")
    p.add_argument("--controller-form", default=None, choices=CONTROLLER_FORMS,
                   help="which controller replays (default: the one that made the trace)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=replay_command)


# ---- plants -------------------------------------------------------------------------
class RandomPlant:
    """A plant whose environment is random but keeps the assumptions: each step it
    picks uniformly among the next inputs the monitor accepts that do not leave the
    environment without a legal move one step later (as far as the interpreted
    strategy can tell).  Seeded; for specs without a simulator of their own."""

    def __init__(self, bundle, *, seed: int = 0, period: float = 1.0):
        self.rng = random.Random(seed)
        self.ref = bundle.controller("interpreted")  # the closed loop, to list legal inputs
        self.period = period
        self.clock = 0.0
        self.started = False

    def _pick(self, options: list[dict]) -> dict:
        if not options:
            raise SpeccUsageError("the random plant has no input the assumptions allow "
                                  "(the environment has no legal move)")
        return self.rng.choice(options)

    def _alive(self, options: list[dict], enter) -> dict:
        """A random option after which the environment can still move (else any)."""
        order = list(options)
        self.rng.shuffle(order)
        saved = self.ref.snapshot()
        for x in order:
            enter(x)
            alive = bool(self.ref.legal_inputs())
            self.ref.restore(saved)
            if alive:
                break
        else:
            x = self._pick(order)
        enter(x)  # the reference follows the executor's controller
        return x

    def sense(self) -> dict:
        if not self.started:
            self.started = True
            return self._alive(self.ref.initial_inputs(), self.ref.reset)
        return self._alive(self._options(), self.ref.step)

    def _options(self) -> list[dict]:
        options = self.ref.legal_inputs()
        if not options:
            raise SpeccUsageError("the random plant has no input the assumptions allow "
                                  "(the environment has no legal move)")
        return options

    def act(self, outputs: Mapping) -> None:
        self._outputs = dict(outputs)

    def tick(self) -> float:
        self.clock += self.period
        return self.clock

    def hold(self) -> float:
        return self.tick()

    def metrics(self) -> dict:
        return {}


def _consts(game) -> dict:
    return dict(game.spec.consts)


def _make_plant(args, bundle):
    if args.plant == "random":
        plant = RandomPlant(bundle, seed=args.seed)
        return plant, {"seed": args.seed}
    if args.plant == "sea-hop":
        from specc.planners.sea.hop_plant import make_sea_hop_plant
        return make_sea_hop_plant(_consts(bundle.game), seed=args.seed), {"seed": args.seed}
    from specc.runtime.hsr_sim import make_hsr_plant, parse_breaks
    opts = {"seed": args.seed, "obstacle_rate": args.obstacle_rate,
            "breaks": parse_breaks(args.breaks) if args.breaks else [],
            "backlog_init": args.backlog}
    if args.people_rate is not None:
        opts["people_rate"] = args.people_rate
    plant = make_hsr_plant(_consts(bundle.game), **opts)
    shown = {**opts, "breaks": args.breaks}
    return plant, shown


def _bundle(args, file: str, defines: dict, init: InitSemantics, seed: int = 0):
    from specc.controllers import SpecBundle
    bundle = SpecBundle.from_file(file, fmt=getattr(args, "fmt", None), defines=defines,
                                  init=init, seed=seed, backend=getattr(args, "backend", "cudd"))
    return bundle, bundle.text


# ---- specc run ------------------------------------------------------------------------
def run_command(args) -> int:
    from specc.compiler import parse_defines
    from specc.runtime import Executor, TraceWriter

    t_start = time.perf_counter()
    init = InitSemantics.parse(args.init)  # --init, parsed here once
    defines = parse_defines(args.defines)
    # `nan <= 0` is false and `inf` never ends: only a positive finite number is plant time
    if args.minutes is not None and not (math.isfinite(args.minutes) and args.minutes > 0):
        raise SpeccUsageError(f"--minutes must be a positive number of minutes, e.g. 30 (got "
                              f"{args.minutes:g})")
    if args.steps is not None and args.steps <= 0:
        raise SpeccUsageError("--steps must be positive")
    if not 0.0 <= args.obstacle_rate <= 1.0:
        raise SpeccUsageError("--obstacle-rate must be in 0..1")
    from specc.cli import stdout_to_stderr  # what a plant's solver prints stays off stdout
    from specc.controllers import UnrealizableError
    if args.plant == "counter":  # an unrealizable spec: no bundle, the user's controller
        from specc.counter_plant import setup_counter_run
        bundle: Any = setup_counter_run(args, defines, init)  # or a SpecBundle, below
        text, plant, plant_options = bundle.text, bundle.plant, {"seed": args.seed}
        for w in bundle.game.warnings:
            print(w.render(text), file=sys.stderr)
        controller, monitor = bundle.controller, bundle.monitor
    else:
        try:
            bundle, text = _bundle(args, args.file, defines, init)
        except UnrealizableError as e:
            print(f"specc: {e.message}; nothing to run" + (
                "; --plant counter --controller MODULE:NAME runs a controller of yours "
                "against the environment's winning strategy" if not args.json else ""),
                file=sys.stderr)
            return 1
        for w in bundle.game.warnings:
            print(w.render(text), file=sys.stderr)
        with stdout_to_stderr():
            plant, plant_options = _make_plant(args, bundle)
        if args.controller:
            from specc.cli_testing import load_controller
            controller = load_controller(args.controller)()
        else:
            controller = bundle.controller(args.controller_form)
        monitor = bundle.monitor()
    ctl_name = args.controller or args.controller_form  # a user's MODULE:NAME, or the form
    synth_s = time.perf_counter() - t_start  # synthesis, code generation and the plant's setup
    minutes = args.minutes if args.minutes is not None else (
        30.0 if args.plant == "hsr-sim" and args.steps is None else None)
    until = minutes * 60.0 if minutes is not None else None
    steps = args.steps if args.steps is not None or until is not None else 100
    header = {"spec": bundle.file, "sha256": hashlib.sha256(text.encode()).hexdigest(),
              "defines": defines, "consts": _consts(bundle.game), "init": bundle.init,
              "strategy_seed": bundle.seed, "controller": ctl_name,
              "policy": args.policy, "plant": args.plant, "plant_options": plant_options}
    out = None
    try:
        trace = None
        if args.trace:
            out = _TraceFile(args.trace)
            trace = TraceWriter(cast(IO[str], out), header)
        progress = _Progress(until, steps) if sys.stderr.isatty() and not args.json else None
        ex = Executor(controller, plant, monitor=monitor, policy=args.policy, trace=trace,
                      on_step=progress.update if progress else None)
        with stdout_to_stderr():
            result = ex.run(steps=steps, until=until)
        if progress:
            progress.done()
    finally:
        if out is not None:
            out.close()
    if args.plot:
        _plot(args, result, f"{bundle.file}: plant {args.plant}, seed {args.seed}, policy "
              f"{args.policy}, controller {ctl_name}")
    summary = {"spec": bundle.file, "plant": args.plant, "controller": ctl_name,
               "policy": args.policy, "seed": args.seed, **result.summary(),
               "synth_s": round(synth_s, 3), "wall_s": round(result.wall_s, 3),
               "total_s": round(time.perf_counter() - t_start, 3),
               "trace": args.trace, "trace_records": len(result.records) if args.trace else None,
               "plot": args.plot}
    missed = False
    if args.plant == "counter":  # the run as a table, and the goals the strategy blocks
        from specc.counter_plant import counter_summary, print_counter_summary
        counter = counter_summary(bundle, result)
        missed = bool(counter["goals_missed"])
        summary["counter"] = {k: v for k, v in counter.items() if k != "lines"}
    if args.json:
        print(json.dumps(summary, sort_keys=True, default=str))
    else:
        _print_summary(summary, args)
        if args.plant == "counter":
            print_counter_summary(counter, bundle.file)
    return 1 if result.guarantee_violations or result.status == "stopped" or missed else 0


class _TraceFile:
    """The file `--trace` names, for `TraceWriter`: an OSError while opening, writing,
    flushing or closing it (a full disk, `/dev/full`) is the user's environment, not a
    bug: a `SpeccUsageError` naming the file and the system's reason."""

    def __init__(self, path: str):
        self.path = path
        try:
            self._f = open(path, "w", encoding="utf-8")
        except OSError as e:
            raise self._error(e) from None

    def _error(self, e: OSError) -> SpeccUsageError:
        return SpeccUsageError(f"cannot write {self.path}: {e.strerror or e}")

    def write(self, text: str) -> int:
        try:
            return self._f.write(text)
        except OSError as e:
            raise self._error(e) from None

    def flush(self) -> None:
        try:
            self._f.flush()
        except OSError as e:
            raise self._error(e) from None

    def close(self) -> None:
        try:
            self._f.close()  # flushes what is left; the file is closed even if that fails
        except OSError as e:
            raise self._error(e) from None


def _plot(args, result, title: str) -> None:
    if args.plant != "hsr-sim":
        raise SpeccUsageError("--plot draws the HSR work cell: use it with --plant hsr-sim")
    from specc.runtime.plot import plot_hsr
    try:
        plot_hsr(result.records, args.plot, title=title)
    except OSError as e:
        raise SpeccUsageError(f"cannot write {args.plot}: {e.strerror or e}") from None


def _print_summary(s: dict, args) -> None:
    keys = [k for k in ("steps", "time_s", "deliveries", "dropoffs", "dropoff_retries",
                        "backlog_min", "backlog_max", "holds", "recoveries") if k in s]
    # names the user chose (files, a controller reference) on one printable line
    print(f"spec        {printable(str(s['spec']))}")
    print(f"plant       {s['plant']} (seed {s['seed']}), controller "
          f"{printable(str(s['controller']))}, "
          f"policy {s['policy']}")
    for k in keys:
        v = s[k]
        label = "plant time" if k == "time_s" else k.replace("_", " ")
        print(f"{label:<11} {f'{v:.1f} s' if k == 'time_s' else v}")
    for label, key in (("assumption", "assumption_violations"),
                       ("guarantee", "guarantee_violations")):
        ev = s[key]
        print(f"{label + 's':<11} {len(ev)} violation(s)")
        for e in ev[:20]:
            line = f" (line {e['line']})" if e.get("line") else ""
            detail = f": {e['detail']}" if e.get("detail") else ""
            print(f"    step {e['step']}: `{e['property']}`{line}{detail}")
        if len(ev) > 20:
            print(f"    ... and {len(ev) - 20} more (see --json or the trace)")
    print(f"status      {s['status']}" + (f": {s['reason']}" if s.get("reason") else ""))
    print(f"time        synthesis {s['synth_s']:.2f} s, run {s['wall_s']:.2f} s, total "
          f"{s['total_s']:.2f} s")
    if s.get("trace"):
        print(f"wrote       {printable(str(s['trace']))} (trace, {s['trace_records']} records)")
    if s.get("plot"):
        print(f"wrote       {printable(str(s['plot']))} (plot)")


class _Progress:
    """A one-line progress bar on stderr (only when it is a terminal)."""

    def __init__(self, until: float | None, steps: int | None):
        self.until, self.steps, self.last = until, steps, -1

    def update(self, rec: dict) -> None:
        frac = rec["time"] / self.until if self.until else (rec["step"] / self.steps
                                                             if self.steps else 0)
        pct = int(100 * min(1.0, frac))
        if pct != self.last:
            self.last = pct
            bar = "#" * (pct // 4)
            sys.stderr.write(f"\r[{bar:<25}] {pct:3d}%  step {rec['step']}  "
                             f"t = {rec['time']:.0f} s")
            sys.stderr.flush()

    def done(self) -> None:
        sys.stderr.write("\n")


# ---- specc replay ---------------------------------------------------------------------
def replay_command(args) -> int:
    from specc.controllers import CONTROLLER_FORMS
    from specc.runtime import TraceError, read_trace

    try:
        with open(args.trace, "rb") as f:  # read_trace decodes each line, naming a bad one
            trace = read_trace(f, args.trace)
    except OSError as e:
        raise SpeccUsageError(f"cannot read {args.trace}: {e.strerror or e}") from None
    if trace.cut_off:
        raise TraceError(trace.cut_off + " (a run that ends writes one); nothing to replay "
                         "against")
    if not trace.records:
        raise TraceError(f"{args.trace}: the trace has no records: nothing to replay")
    header = trace.header
    spec = args.spec or header.get("spec")
    if not spec:
        raise SpeccUsageError(f"{args.trace}: the trace names no spec; pass --spec")
    if not os.path.exists(spec):
        raise SpeccUsageError(f"{args.trace}: its spec {spec} does not exist here; pass --spec")
    form = args.controller_form or header.get("controller", "python")
    if form not in CONTROLLER_FORMS:
        raise TraceError(f"{args.trace}:1: the trace was made by a controller form specc does "
                         f"not know ({form!r}); pass --controller-form "
                         + "|".join(CONTROLLER_FORMS))
    # the runtime keeps the reading as its name in the trace header: parsed here
    init = InitSemantics.parse(header.get("init", DEFAULT_INIT))
    bundle, text = _bundle(args, spec, dict(header.get("defines") or {}), init,
                           header.get("strategy_seed", 0))
    digest = hashlib.sha256(text.encode()).hexdigest()
    changed = header.get("sha256") not in (None, digest)
    _check_names(trace, bundle.schema, spec)
    result = replay(bundle.controller(form), trace.records)
    result.update({"trace": args.trace, "spec": spec, "controller": form,
                   "spec_changed": changed, "format": trace.version})
    if args.json:
        print(json.dumps(result, sort_keys=True, default=str))
    else:
        if changed:
            print(f"note: {spec} changed since the trace was recorded (SHA-256 differs)")
        if trace.version < 2:
            print(f"note: {args.trace} is a trace of format 1, which has no end record: "
                  "whether the run was cut off short cannot be told")
        if result["divergence"] is None:
            print(f"replay      {result['steps']} records: the {form} controller reproduces "
                  "every step")
        else:
            d = result["divergence"]
            print(f"replay      diverges at step {d['step']} (record {d['record']}, "
                  f"action {d['action']}): {d['what']}")
    return 0 if result["divergence"] is None else 1


def _check_names(trace, schema: Mapping, spec: str) -> None:
    """Every record's inputs and outputs are the spec's, with values of their types
    (`contract.check_inputs` without the domains): `TraceError` at the record, the
    same for every controller form.  A value outside its domain is left to the
    controller, whose refusal is a divergence."""
    from specc.runtime import TraceError
    from specc.synth.contract import InputError, check_inputs

    ins = [e["name"] for e in schema["inputs"]]
    outs = {e["name"] for e in schema["outputs"]}
    for i, rec in enumerate(trace.records):
        try:
            check_inputs(schema["inputs"], rec["inputs"], domains=False)
        except InputError as e:
            hint = "" if set(rec["inputs"]) == set(ins) else \
                f" (the inputs of {spec} are {', '.join(ins) or 'none'}: a trace of another spec?)"
            raise TraceError(f"{trace.where(i)}: {e.message}{hint}") from None
        got = rec.get("outputs")
        if got is not None and set(got) != outs:
            missing, extra = sorted(outs - set(got)), sorted(set(got) - outs)
            raise TraceError(f"{trace.where(i)}: the recorded outputs are not those of {spec}"
                             + (f"; missing: {', '.join(missing)}" if missing else "")
                             + (f"; unknown: {', '.join(extra)}" if extra else ""))


def replay(controller, records: list[dict]) -> dict:
    """Feed the trace's inputs to `controller`; the first divergence or None."""
    from specc.runtime.executor import _refused

    def call(fn, *a):
        try:
            return fn(*a), None
        except Exception as e:  # every form's refusal is an AssumptionViolation
            if _refused(e):
                return None, "refused"
            raise

    def diverge(i, rec, what):
        return {"steps": i, "divergence": {"record": i + 1, "step": rec.get("step"),
                                           "action": rec["action"], "what": what}}

    for i, rec in enumerate(records):
        action, x, want = rec["action"], rec["inputs"], rec.get("outputs")
        if action == "stop":
            continue
        if action == "hold":
            continue  # refused in the run: the controller kept its state, so do we
        if action == "recover":
            if not callable(getattr(controller, "resume", None)):
                return diverge(i, rec, "the trace recovers, and this controller form cannot "
                               "resume (use --controller-form interpreted)")
            got, err = call(controller.resume, x, records[i - 1].get("outputs") if i else None)
        else:
            got, err = call(controller.reset if action == "reset" else controller.step, x)
        if err:
            return diverge(i, rec, "the controller refuses the recorded inputs")
        if want is not None and got != want:
            diff = ", ".join(f"{k}: trace {want.get(k)!r}, now {got.get(k)!r}"
                             for k in sorted(set(want) | set(got)) if want.get(k) != got.get(k))
            return diverge(i, rec, f"outputs differ ({diff})")
    return {"steps": len(records), "divergence": None}
