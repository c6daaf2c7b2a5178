"""Generated controllers agree with the interpreted strategy, step by step.

Every controller of one spec is run on the same environment traces: the
interpreted strategy (`specc.synth.interpret`, BDD queries: the reference), the
interpreted explicit machine and its minimised form, and the generated Python
and C controllers in each form (explicit, explicit from the minimised machine,
symbolic).  The C code is compiled with gcc (`-std=c99 -Wall -Wextra -Werror
-pedantic`) into a shared object and called through ctypes; a small C driver
replays a trace under `-fsanitize=address,undefined`.  Traces follow the
environment's assumptions (the next inputs are drawn among those the reference
lists as legal), with now and then an input it does not allow, which every
controller must refuse, leaving its state unchanged.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import pathlib
import random
import shutil
import subprocess
import sys
import tempfile

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from specc.cli import main
from specc.compiler import compile_text
from specc.codegen import c_fields, generate
from specc.codegen.cbinding import CController
from specc.codegen.c import c_explicit
from specc.codegen.model import ExplicitTables, meta
from specc.lang import SpeccUsageError
from specc.synth import solve
from specc.synth.contract import AssumptionViolation, InputError, NotResetError
from specc.synth.interpret import InterpretedController
from specc.synth.minimize import minimize
from specc.synth.strategy import explicit, extract

from conftest import ROOT, SMALL, compile_example
from specgen import specs

GCC = shutil.which("gcc")
needs_gcc = pytest.mark.skipif(GCC is None, reason="gcc is not installed")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
VARIANTS = ("explicit", "minimized", "symbolic")  # generated forms (Python and C each)
STATUS = {0: "ok", 1: "assumption", 2: "not reset", 3: "null"}


# ---- building every controller of a spec ---------------------------------------------

def _strategy(text: str, name: str = "<spec>", init: str = "forall-exists", seed: int = 0):
    return _solved(compile_text(text, name), init, seed)


def _example(name: str):
    """(game, strategy) of `examples/<name>`."""
    return _solved(compile_example(name))


def _solved(game, init: str = "forall-exists", seed: int = 0):
    sol = solve(game, init=init, early_stop=False, keep_iterates=True)
    if not sol.realizable:
        return game, None
    return game, extract(game, sol, seed=seed)


def _texts(strategy, machine=None, minimized=None) -> dict[str, dict[str, str]]:
    """variant -> target -> {suffix: text}, for the three forms and both targets."""
    machine = machine if machine is not None else explicit(strategy)
    minimized = minimized if minimized is not None else minimize(machine, hide_monitors=True)
    out = {}
    for variant, form, m in (("explicit", "explicit", machine), ("minimized", "explicit", minimized),
                             ("symbolic", "symbolic", None)):
        out[variant] = {}
        for target in ("python", "c"):
            g = generate(strategy, target, form=form, machine=m, prefix=f"c_{variant}",
                         base=f"ctl_{variant}")
            assert g.form == form
            out[variant][target] = g.files
    return out


def _load_python(text: str, name: str):
    ns = {"__name__": name}
    exec(compile(text, f"<{name}>", "exec"), ns)
    return ns


def _compile_c(files: dict[str, dict[str, str]], where: pathlib.Path, *,
               extra: list[str] = (), out: str = "libctl.so", sources: list[str] = ()):
    for variant, fs in files.items():
        (where / f"ctl_{variant}.h").write_text(fs[".h"])
        (where / f"ctl_{variant}.c").write_text(fs[".c"])
    srcs = [str(where / f"ctl_{v}.c") for v in files] + list(sources)
    cmd = [GCC, *CFLAGS, "-O2", *extra, *srcs, "-o", str(where / out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, f"gcc failed:\n{r.stderr}"
    assert r.stderr == "", f"gcc warned:\n{r.stderr}"
    return where / out


class Bundle:
    """Every controller of one strategy; `fresh()` makes a new set of them."""

    def __init__(self, game, strategy, where: pathlib.Path | None, *, c: bool = True):
        self.game, self.strategy = game, strategy
        self.machine = explicit(strategy)
        self.minimized = minimize(self.machine, hide_monitors=True)
        self.texts = _texts(strategy, self.machine, self.minimized)
        self.py = {v: _load_python(self.texts[v]["python"][".py"], f"gen_{v}") for v in VARIANTS}
        self.lib = None
        if c and GCC is not None and where is not None:
            path = _compile_c({v: self.texts[v]["c"] for v in VARIANTS}, where,
                              extra=["-shared", "-fPIC"])
            self.lib = ctypes.CDLL(str(path))

    def fresh(self) -> dict:
        out = {"ref": InterpretedController(self.strategy),
               "graph": InterpretedController(self.machine, game=self.game),
               "graph-min": InterpretedController(self.minimized, game=self.game)}
        for v in VARIANTS:
            out[f"py-{v}"] = self.py[v]["Controller"]()
        if self.lib is not None:
            for v in VARIANTS:
                out[f"c-{v}"] = CController(self.lib, f"c_{v}", self.py[v]["SCHEMA"])
        return out


def _error(fn, *args) -> str | None:
    """The name of the exception class `fn(*args)` raises, or None.

    (No exception object outlives the call: a traceback kept in a test's frame
    makes a reference cycle through the BDD managers, which CUDD does not like
    to see collected.)"""
    try:
        fn(*args)
    except Exception as e:  # the generated modules have their own exception classes
        return type(e).__name__
    return None


def _refused(ctrl, method: str, inputs: dict) -> bool:
    name = _error(getattr(ctrl, method), inputs)
    assert name in (None, "AssumptionViolation"), name
    return name == "AssumptionViolation"


def _states(ctrls: dict) -> dict:
    return {k: c.state for k, c in ctrls.items() if hasattr(c, "state")}


def _same_states(ctrls: dict) -> None:
    states = _states(ctrls)
    full = states["ref"]
    for k, s in states.items():
        # minimised machines keep no goal counter: compare what they keep
        assert s == {n: full[n] for n in s}, k
        if "min" not in k and "minimized" not in k:
            assert s == full, k


def _domain(entry: dict, *, wide: bool) -> list:
    if entry["type"] == "bool":
        return [False, True]
    if entry["type"] == "enum":
        return list(entry["values"])
    lo, hi = entry["lo"], entry["hi"]
    extra = [lo - 1, hi + 1] if wide and -120 < lo and hi < 120 else []
    return list(range(lo, hi + 1)) + extra


def _live(bundle: Bundle, node: int, legal: list[dict]) -> list[dict]:
    """The legal inputs after which the environment still has a legal move."""
    m = bundle.machine
    names = m.inputs
    alive = {tuple(m.states[s].values[n] for n in names) for s in m.successors(node)
             if m.transitions[s]}
    return [x for x in legal if tuple(x[n] for n in names) in alive] or legal


def run_trace(bundle: Bundle, pick, length: int, *, live: bool = False) -> int:
    """Run every controller on one trace; `pick(options) -> option` drives it.  Steps taken.

    `live`: prefer inputs after which the environment can still move (in HSR most
    inputs lead to states where its assumptions leave it no move)."""
    ctrls = bundle.fresh()
    ref = ctrls["ref"]
    ins_schema = ref.schema["inputs"]
    some = {e["name"]: _domain(e, wide=False)[0] for e in ins_schema}
    for c in ctrls.values():
        assert _error(c.step, some) == "NotResetError"
    starts = ref.initial_inputs()
    assert starts == ctrls["graph"].initial_inputs()
    if not starts:
        return 0
    if live:
        m = bundle.machine
        names = m.inputs
        alive = {tuple(s.values[k] for k in names) for s, ts in zip(m.states, m.transitions)
                 if s.initial and ts}
        starts = [x for x in starts if tuple(x[k] for k in names) in alive] or starts
    x = pick(starts)
    outs = {k: c.reset(x) for k, c in ctrls.items()}
    assert all(o == outs["ref"] for o in outs.values()), (x, outs)
    _same_states(ctrls)
    steps = 0
    for _ in range(length):
        legal = ref.legal_inputs()
        assert legal == ctrls["graph"].legal_inputs()
        if pick([False, False, False, True]) or not legal:
            # an input the assumptions do not allow (perhaps outside its range): refused by all
            bad = {e["name"]: pick(_domain(e, wide=True)) for e in ins_schema}
            if bad not in legal:
                before = _states(ctrls)
                for k, c in ctrls.items():
                    assert _refused(c, "step", bad), (k, bad)
                assert _states(ctrls) == before
        if not legal:
            break
        x = pick(_live(bundle, ctrls["graph"].node, legal) if live else legal)
        outs = {k: c.step(x) for k, c in ctrls.items()}
        assert all(o == outs["ref"] for o in outs.values()), (steps, x, outs)
        _same_states(ctrls)
        steps += 1
    return steps


# ---- the examples -----------------------------------------------------------------------

@pytest.fixture(scope="module")
def bundles(tmp_path_factory):
    cache: dict[str, Bundle] = {}

    def get(name: str) -> Bundle:
        if name not in cache:
            game, strategy = _example(name)
            cache[name] = Bundle(game, strategy, tmp_path_factory.mktemp(name.split(".")[0]))
        return cache[name]
    return get


@pytest.mark.parametrize("name", SMALL)
@settings(max_examples=15, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_examples_agree_step_by_step(bundles, name, data):
    b = bundles(name)
    run_trace(b, lambda xs: data.draw(st.sampled_from(xs)), 25)


def _live_pick(rng: random.Random):
    return lambda xs: rng.choice(xs)


def test_hsr_controllers_agree(tmp_path):
    """The HSR delivery controller (about 10,500 states): every form, a few long traces."""
    game, strategy = _example("hsr_delivery.gr1")
    b = Bundle(game, strategy, tmp_path)
    assert len(b.machine.states) > 5000
    rng = random.Random(4)
    total = sum(run_trace(b, _live_pick(rng), 40, live=True) for _ in range(8))
    assert total >= 100


# ---- random specs -----------------------------------------------------------------------

@needs_gcc
@settings(max_examples=25, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(text=specs(), init=st.sampled_from(["forall-exists", "forall-exists", "forall-forall",
                                          "exists-forall", "exists-exists"]),
       seed=st.sampled_from([0, 0, 3]), data=st.data())
def test_random_specs_agree_step_by_step(text, init, seed, data):
    game, strategy = _strategy(text, "<random>", init=init, seed=seed)
    if strategy is None:
        del game  # no BDD may sit in the frame of the exception `assume` raises
        assume(False)
    with tempfile.TemporaryDirectory() as d:
        b = Bundle(game, strategy, pathlib.Path(d))
        for _ in range(2):
            run_trace(b, lambda xs: data.draw(st.sampled_from(xs)), 12)


def test_several_initial_states_reset_to_the_least():
    """forall-forall: reset takes the least initial state (by codes: enumerations in
    declaration order), spec variables in order."""
    text = ("env x : bool\nsys c : {red, green, blue}\nsys y : 0..3\n"
            "guarantee init c != red | y = 2\nguarantee always eventually y = 3\n")
    game, strategy = _strategy(text, init="forall-forall")
    b = Bundle(game, strategy, None, c=False)
    for x in (False, True):
        outs = {k: c.reset({"x": x}) for k, c in b.fresh().items()}
        assert all(o == {"c": "red", "y": 2} for o in outs.values()), outs


# ---- the Python API --------------------------------------------------------------------

@pytest.mark.parametrize("variant", VARIANTS)
def test_python_errors(bundles, variant):
    b = bundles("grid_robot.gr1")
    mod = b.py[variant]
    c = mod["Controller"]()
    schema = mod["SCHEMA"]
    assert [e["name"] for e in schema["inputs"]] == ["door"]
    assert schema["inputs"][0] == {"name": "door", "type": "enum", "values": ("open", "closed")}
    assert schema["outputs"] == ({"name": "pos", "type": "int", "lo": 0, "hi": 17},)
    with pytest.raises(mod["NotResetError"]):
        c.step({"door": "open"})
    assert c.state is None
    start = InterpretedController(b.strategy).initial_inputs()[0]
    out = c.reset(start)
    out["pos"] = -1  # the caller's copy
    assert c.reset(start)["pos"] != -1
    before = c.state
    for bad, exc in (({}, "InputError"), ({"door": "open", "x": 1}, "InputError"),
                     ({"door": 1}, "InputError"), ([("door", "open")], "InputError"),
                     ({"door": "ajar"}, "AssumptionViolation")):
        with pytest.raises(mod[exc]):
            c.step(bad)
        assert c.state == before
    assert issubclass(mod["AssumptionViolation"], ValueError)
    assert issubclass(mod["AssumptionViolation"], mod["ControllerError"])


def test_interpreter_errors(bundles):
    b = bundles("arbiter.gr1")
    c = InterpretedController(b.strategy)
    with pytest.raises(NotResetError):
        c.step({"r[1]": False, "r[2]": False, "r[3]": False})
    with pytest.raises(InputError):
        c.reset({"r[1]": False})
    with pytest.raises(InputError):
        c.reset({"r[1]": "no", "r[2]": False, "r[3]": False})
    assert c.reset({"r[1]": 0, "r[2]": False, "r[3]": False}) == \
        {"g[1]": False, "g[2]": False, "g[3]": False}
    assert c.state["__goal"] == 0 and "__resp1" in c.state
    assert [e["name"] for e in c.schema["internal"]] == ["__resp1", "__resp2", "__resp3", "__goal"]


def test_generated_python_has_no_specc_dependency(bundles):
    b = bundles("until.gr1")
    for v in VARIANTS:
        text = b.texts[v]["python"][".py"]
        assert "specc" not in "".join(line for line in text.splitlines()
                                      if line.startswith(("import", "from")))
        assert b.strategy.game.spec.source.encode() and \
            hashlib.sha256(b.game.spec.source.encode()).hexdigest() in text
        assert "generator specc " in text


# ---- determinism ------------------------------------------------------------------------

def _digest(texts) -> str:
    h = hashlib.sha256()
    for v in sorted(texts):
        for t in sorted(texts[v]):
            for suffix in sorted(texts[v][t]):
                h.update(f"{v}/{t}/{suffix}\0".encode())
                h.update(texts[v][t][suffix].encode())
    return h.hexdigest()


@pytest.mark.parametrize("name", SMALL)
def test_generated_code_is_byte_identical_across_runs(name):
    runs = [_texts(_example(name)[1]) for _ in range(2)]
    assert runs[0] == runs[1]
    for v in VARIANTS:
        for t in ("python", "c"):
            for text in runs[0][v][t].values():
                assert "generator specc" in text and "sha256" in text


_PROCESS = r"""
import hashlib, sys
sys.path.insert(0, {tests!r})
from test_codegen import _digest, _example, _texts
from specc.codegen import generate
for name in {names!r}:
    print(name, _digest(_texts(_example(name)[1])))
s = _example("hsr_delivery.gr1")[1]
for target in ("python", "c"):
    files = generate(s, target, form="symbolic").files
    print("hsr", target, hashlib.sha256("".join(files[k] for k in sorted(files)).encode()).hexdigest())
"""


def test_generated_code_is_byte_identical_across_processes():
    code = _PROCESS.format(tests=str(ROOT / "tests"), names=SMALL)
    outs = []
    for seed in ("0", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, cwd=str(ROOT), timeout=300)
        assert r.returncode == 0, r.stderr
        outs.append(r.stdout)
    assert outs[0] == outs[1]
    assert outs[0].count("\n") == len(SMALL) + 2


# ---- C: warnings, sanitizers, status codes ------------------------------------------------

_DRIVER = r"""
#include <stdio.h>
#include <string.h>
{includes}

/* replay "r|s v1 v2 ..." lines (inputs as integers, enumerations as indices) */
int main(void)
{{
    char op;
{decls}
    while (scanf(" %c", &op) == 1) {{
        long v[{nin}];
        int k, rc = 0;
        for (k = 0; k < {nin}; ++k) {{
            if (scanf("%ld", &v[k]) != 1) {{
                return 9;
            }}
        }}
{body}
    }}
    return 0;
}}
"""


def _driver(variants, schema) -> str:
    includes = "\n".join(f'#include "ctl_{v}.h"' for v in variants)
    decls = []
    body = []
    for v in variants:
        p = f"c_{v}"
        decls.append(f"    {p}_state_t st_{v};\n    {p}_inputs_t in_{v};\n    {p}_outputs_t out_{v};")
        decls.append(f"    memset(&st_{v}, 0, sizeof st_{v});")
    for v in variants:
        p = f"c_{v}"
        ins, outs = c_fields(schema, p)
        body.append(f"        memset(&in_{v}, 0, sizeof in_{v});")
        for k, f in enumerate(ins):
            cast = f.ctype if f.kind != "bool" else "bool"
            body.append(f"        in_{v}.{f.field} = ({cast})v[{k}];")
        body.append(f"        rc = op == 'r' ? {p}_reset(&st_{v}, &in_{v}, &out_{v}) : "
                    f"{p}_step(&st_{v}, &in_{v}, &out_{v});")
        body.append('        printf("%d", rc);')
        body.append("        if (rc == 0) {")
        for f in outs:
            body.append(f'            printf(" %ld", (long)out_{v}.{f.field});')
        body.append("        }")
        body.append('        printf("\\n");')
        # NULL arguments are refused with CTRL_ERR_NULL
        body.append(f'        if ({p}_step(NULL, &in_{v}, &out_{v}) != 3 || '
                    f'{p}_reset(&st_{v}, NULL, &out_{v}) != 3) {{\n            return 7;\n        }}')
    return _DRIVER.format(includes=includes, decls="\n".join(decls),
                          nin=max(len(schema["inputs"]), 1),
                          body="\n".join(body))


def _as_int(entry, v) -> int:
    if entry["type"] == "enum":
        return entry["values"].index(v) if v in entry["values"] else len(entry["values"])
    return int(v)


@needs_gcc
@pytest.mark.parametrize("name", ["arbiter.gr1", "grid_robot.gr1", "until.gr1"])
def test_c_under_sanitizers(bundles, name, tmp_path):
    b = bundles(name)
    schema = b.py["explicit"]["SCHEMA"]
    (tmp_path / "driver.c").write_text(_driver(VARIANTS, schema))
    exe = _compile_c({v: b.texts[v]["c"] for v in VARIANTS}, tmp_path,
                     extra=["-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                            "-I", str(tmp_path)],
                     out="driver", sources=[str(tmp_path / "driver.c")])
    # a trace: the reference's answers, with refused inputs mixed in
    rng = random.Random(7)
    ref = InterpretedController(b.strategy)
    lines, expect = [], []
    entries = schema["inputs"]

    def emit(op, x, out):
        lines.append(op + " " + " ".join(str(_as_int(e, x[e["name"]])) for e in entries))
        row = "0 " + " ".join(str(_as_int(e, out[e["name"]])) for e in schema["outputs"]) \
            if out is not None else "1"
        expect.extend([row.strip()] * len(VARIANTS))

    x = rng.choice(ref.initial_inputs())
    emit("r", x, ref.reset(x))
    for _ in range(60):
        legal = ref.legal_inputs()
        if not legal:
            break
        if rng.random() < 0.2:
            y = {e["name"]: rng.choice(_domain(e, wide=True)) for e in entries}
            if y not in legal:
                emit("s", y, None)
        x = rng.choice(legal)
        emit("s", x, ref.step(x))
    env = {**os.environ, "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0",
           "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
    r = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                       text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert r.stdout.split("\n")[:-1] == expect


@needs_gcc
def test_c_status_codes(bundles):
    b = bundles("grid_robot.gr1")
    for v in VARIANTS:
        c = CController(b.lib, f"c_{v}", b.py[v]["SCHEMA"])
        start = InterpretedController(b.strategy).initial_inputs()[0]
        assert c.raw(c._step, start)[0] == 2  # a zeroed state is not reset
        assert c.raw(c._reset, start)[0] == 0
        snapshot = c.state_buf.raw
        assert c.raw(c._step, {"door": "nope"})[0] == 1  # enumeration index out of range
        assert c.state_buf.raw == snapshot


def test_explicit_c_needs_at_most_64_input_bits():
    game, strategy = _strategy("env x : bool\nsys y : bool\n")
    schema = {"inputs": (), "outputs": (), "internal": ()}
    t = ExplicitTables(schema, [], 65, [()], [()], [0, 0], [], [], [0], [0])
    with pytest.raises(SpeccUsageError, match="symbolic"):
        c_explicit(t, meta(strategy, "explicit", "?"))


@needs_gcc
def test_c_without_inputs_or_outputs(tmp_path):
    """Degenerate specs still give warning-free C (no empty structs or arrays)."""
    for text in ("sys y : bool\nguarantee always eventually y\n",
                 "env x : bool\nsys m : bool\nguarantee G (x -> F m)\n",
                 "env x : bool\nsys y : bool\nassume init false\n"):  # no state at all
        _game, strategy = _strategy(text)
        files = {}
        for form in ("explicit", "symbolic"):
            g = generate(strategy, "c", form=form, prefix=f"c_{form}", base=f"ctl_{form}")
            files[form] = g.files
        _compile_c(files, tmp_path, extra=["-shared", "-fPIC"])
        for form in ("explicit", "symbolic"):
            mod = _load_python(generate(strategy, "python", form=form).files[".py"], "gen")
            c = mod["Controller"]()
            ins = {e["name"]: False for e in mod["SCHEMA"]["inputs"]}
            if "init false" in text:
                assert _error(c.reset, ins) == "AssumptionViolation"
            else:
                c.reset(ins)
                assert _error(c.step, {**ins, "bogus": 1}) == "InputError"


# ---- the command line ---------------------------------------------------------------------

def test_cli_synth_python(tmp_path, capsys):
    spec = str(ROOT / "examples" / "arbiter.gr1")
    out = tmp_path / "ctl.py"
    assert main(["synth", spec, "--emit", "python", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "108 states, 288 transitions" in err and "minimised" in err and "verified" in err
    import importlib.util
    sp = importlib.util.spec_from_file_location("ctl_cli", out)
    mod = importlib.util.module_from_spec(sp)
    sp.loader.exec_module(mod)
    ref = InterpretedController(_strategy((ROOT / "examples" / "arbiter.gr1").read_text())[1])
    c = mod.Controller()
    x = {"r[1]": True, "r[2]": False, "r[3]": False}
    assert c.reset(x) == ref.reset(x)
    for x in ref.legal_inputs()[:3]:
        assert c.step(x) == ref.step(x)
        break
    first = out.read_bytes()
    assert main(["synth", spec, "--emit", "python", "-o", str(out)]) == 0
    assert out.read_bytes() == first
    assert main(["synth", spec, "--emit", "python", "--form", "symbolic"]) == 0
    text = capsys.readouterr().out
    assert 'FORM = "symbolic"' in text


@needs_gcc
def test_cli_synth_c(tmp_path, capsys):
    spec = str(ROOT / "examples" / "until.gr1")
    base = tmp_path / "until_ctl"
    assert main(["synth", spec, "--emit", "c", "-o", str(base), "--prefix", "u"]) == 0
    h, c = base.with_suffix(".h"), base.with_suffix(".c")
    assert '#include "until_ctl.h"' in c.read_text()
    assert "u_status_t u_step(u_state_t *state" in h.read_text()
    r = subprocess.run([GCC, *CFLAGS, "-c", str(c), "-o", str(tmp_path / "x.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "", r.stderr


def test_cli_synth_unrealizable_writes_nothing(tmp_path, capsys):
    spec = str(ROOT / "examples" / "arbiter.gr1")
    out = tmp_path / "ctl.py"
    assert main(["synth", spec, "-D", "IMMEDIATE=1", "--emit", "python", "-o", str(out)]) == 1
    assert not out.exists()
    assert "UNREALIZABLE" in capsys.readouterr().err


def test_cli_synth_invalid(tmp_path, capsys):
    bad = tmp_path / "bad.gr1"
    bad.write_text("sys y : bool\nguarantee always z\n")
    assert main(["synth", str(bad), "--emit", "python"]) == 2
    with pytest.raises(SystemExit) as exit_:
        main(["synth", str(ROOT / "examples" / "until.gr1"), "--emit", "pascal"])
    assert exit_.value.code == 2
    del exit_
    assert main(["synth", str(ROOT / "examples" / "until.gr1"), "--emit", "c", "-o",
                 str(tmp_path / "no" / "such" / "dir")]) == 2
    capsys.readouterr()
