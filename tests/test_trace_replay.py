"""Malformed traces and bad inputs: every controller form gives the same answer.

Issue 15, item 11.  `runtime.trace.read_trace` checks a trace's structure and
types (one validation for every form), `specc replay` checks its inputs and
outputs against the spec's schema, and the C binding checks inputs as the other
forms do (`synth.contract.check_inputs`).  So the same bad trace gives the same
exit status with `--controller-form interpreted`, `python` and `c`: 2 for a
trace that is not a valid record of a run of this spec, 1 for one the controller
does not reproduce (an input outside its range refused), 0 for a good one.  A
trace ends with an end record written when the run finishes; one without it is
cut off (exit 2), unless it is of format 1, which had none.
"""
from __future__ import annotations

import json
import shutil

import pytest

from specc.cli import main
from specc.controllers import SpecBundle
from specc.runtime import TraceError, TraceWriter, read_trace

FORMS = ("interpreted", "python", "c")
needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")

TINY = """
env r : bool
env n : 0..3
env m : {idle, busy}
sys g : bool
sys k : 0..3
guarantee always (g <-> r)
guarantee always (k = n)
"""
OTHER = """
env q : bool
sys h : bool
guarantee always (h <-> q)
"""


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """(folder, the lines of a good trace of TINY: a header, 6 records, the end)."""
    d = tmp_path_factory.mktemp("traces")
    (d / "tiny.gr1").write_text(TINY)
    (d / "other.gr1").write_text(OTHER)
    out = d / "good.jsonl"
    assert main(["run", str(d / "tiny.gr1"), "--plant", "random", "--steps", "6", "--seed", "1",
                 "--trace", str(out), "--json"]) == 0
    return d, out.read_bytes().splitlines()


def _obj(line: bytes) -> dict:
    return json.loads(line)


def _line(obj: dict) -> bytes:
    return json.dumps(obj).encode()


def _step(lines, i, **change):
    """Record i (1: the reset) with its inputs changed."""
    rec = _obj(lines[i])
    rec["inputs"].update(change)
    return lines[:i] + [_line(rec)] + lines[i + 1:]


def _set(lines, i, key, value):
    rec = _obj(lines[i])
    rec[key] = value
    return lines[:i] + [_line(rec)] + lines[i + 1:]


def _drop_input(lines, i, name):
    rec = _obj(lines[i])
    del rec["inputs"][name]
    return lines[:i] + [_line(rec)] + lines[i + 1:]


def _bump(lines, i, name, by):
    rec = _obj(lines[i])
    rec["inputs"][name] += by
    return lines[:i] + [_line(rec)] + lines[i + 1:]


def _other_spec(lines, d):
    head = _obj(lines[0])
    head["spec"] = str(d / "other.gr1")
    return [_line(head)] + lines[1:]


# name -> (the bad trace from the good lines and the folder, exit status, what stderr says)
BAD = {
    "not UTF-8": (lambda ls, d: ls[:2] + [ls[2][:-1] + b'\xff}'] + ls[3:], 2, ":3: not UTF-8"),
    "a step before the header": (lambda ls, d: [ls[1], ls[0]] + ls[2:], 2, ":1: not a specc"),
    "a second header": (lambda ls, d: ls[:3] + [ls[0]] + ls[3:], 2, ":4: a second header"),
    'input "x" for a bool': (lambda ls, d: _step(ls, 2, r="x"), 2, "must be a bool"),
    "input 1.5": (lambda ls, d: _step(ls, 2, n=1.5), 2, ":3: input 'n' is 1.5"),
    "input null": (lambda ls, d: _step(ls, 3, n=None), 2, ":4: input 'n' is null"),
    'input "false" for a bool': (lambda ls, d: _step(ls, 1, r="false"), 2, "must be a bool"),
    "input 2 for a bool": (lambda ls, d: _step(ls, 2, r=2), 2, "must be a bool"),
    "an input missing": (lambda ls, d: _drop_input(ls, 2, "m"), 2, "missing input 'm'"),
    "an extra input": (lambda ls, d: _step(ls, 2, z=True), 2, "unknown input name(s): z"),
    "outputs as []": (lambda ls, d: _set(ls, 2, "outputs", []), 2, "'outputs' must be"),
    "an output missing": (lambda ls, d: _set(ls, 2, "outputs", {"g": False}), 2, "outputs"),
    "defines as a list": (lambda ls, d: [_line({**_obj(ls[0]), "defines": ["N=3"]})] + ls[1:],
                          2, ":1: 'defines' must be"),
    "a header naming another spec": (_other_spec, 2, "missing input 'q'"),
    "an unknown action": (lambda ls, d: _set(ls, 2, "action", "jump"), 2, "'action' must be"),
    "step as a string": (lambda ls, d: _set(ls, 2, "step", "1"), 2, "'step' must be"),
    "header only": (lambda ls, d: ls[:1], 2, "cut off after the header"),
    "cut off": (lambda ls, d: ls[:4], 2, "cut off after step 2"),
    "a record after the end": (lambda ls, d: ls + [ls[2]], 2, "after the end record"),
    "an end record counting other records": (
        lambda ls, d: ls[:-1] + [_line({**_obj(ls[-1]), "records": 5})], 2,
        "the end record counts 5 records, the trace has 6"),
    "a record missing": (lambda ls, d: ls[:3] + ls[4:], 2, ":4: step 3 after step 1"),
    "an input out of range": (lambda ls, d: _bump(ls, 2, "n", 256), 1, "refuses the recorded"),
}


@needs_gcc
@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_trace_gets_the_same_exit_status_with_every_form(good, case, form, capsys):
    d, lines = good
    make, status, said = BAD[case]
    p = d / f"bad-{form}.jsonl"
    p.write_bytes(b"\n".join(make(lines, d)) + b"\n")
    capsys.readouterr()
    assert main(["replay", str(p), "--controller-form", form]) == status, case
    cap = capsys.readouterr()
    assert said in (cap.err if status == 2 else cap.out), cap
    assert "Traceback" not in cap.err and "internal error" not in cap.err


@needs_gcc
@pytest.mark.parametrize("form", FORMS)
def test_the_good_trace_replays(good, form, capsys):
    d, lines = good
    assert _obj(lines[-1]) == {"end": True, "records": 6, "steps": 6, "status": "completed",
                               "reason": ""}
    p = d / "good.jsonl"
    assert main(["replay", str(p), "--controller-form", form]) == 0
    assert "reproduces every step" in capsys.readouterr().out


def test_a_format_1_trace_without_an_end_record_still_replays(good, capsys):
    """Traces written before the end record existed (format 1) are read as they were,
    with a note that a cut-off one cannot be told from a complete one."""
    d, lines = good
    head = {**_obj(lines[0]), "specc_trace": 1}
    p = d / "old.jsonl"
    p.write_bytes(b"\n".join([_line(head)] + lines[1:-1]) + b"\n")
    assert main(["replay", str(p), "--controller-form", "python"]) == 0
    out = capsys.readouterr().out
    assert "format 1" in out and "reproduces every step" in out
    p.write_bytes(_line(head) + b"\n")
    assert main(["replay", str(p)]) == 2
    assert "no records" in capsys.readouterr().err


def test_read_trace_returns_the_end_record(good):
    _d, lines = good
    t = read_trace([ln.decode() for ln in lines], "t.jsonl")
    assert len(t.records) == 6 and t.end["steps"] == 6 and t.header["spec"].endswith("tiny.gr1")
    assert t.line_of(0) == 2
    with pytest.raises(TraceError, match="t.jsonl:2: input 'r' is null"):
        read_trace([lines[0].decode(), '{"step": 0, "action": "reset", "inputs": {"r": null}}'],
                   "t.jsonl")


def test_an_interrupted_run_ends_its_trace(tmp_path):
    """The end record says how the run ended, an interrupted one too."""
    import io

    from specc.runtime import Executor

    class Plant:
        def __init__(self):
            self.n = 0

        def sense(self):
            self.n += 1
            if self.n == 4:
                raise KeyboardInterrupt
            return {"q": self.n % 2 == 0}

        def act(self, outputs):
            pass

        def tick(self):
            return float(self.n)

    b = SpecBundle(OTHER, "other.gr1")
    buf = io.StringIO()
    res = Executor(b.controller("python"), Plant(), monitor=b.monitor(),
                   trace=TraceWriter(buf, {"spec": "other.gr1"})).run(steps=10)
    assert res.status == "interrupted"
    t = read_trace(buf.getvalue().splitlines())
    assert t.end == {"end": True, "records": 3, "steps": 3, "status": "interrupted",
                     "reason": "interrupted by the user"}


# ---- the C binding checks its inputs as every other form does -----------------------------
BAD_INPUTS = [
    {"r": "false", "n": 1, "m": "idle"}, {"r": None, "n": 1, "m": "idle"},
    {"r": 2, "n": 1, "m": "idle"}, {"r": True, "n": 258, "m": "idle"},
    {"r": True, "n": -1, "m": "idle"}, {"r": True, "n": 1.0, "m": "idle"},
    {"r": True, "n": "1", "m": "idle"}, {"r": True, "n": 1, "m": "nope"},
    {"r": True, "n": 1, "m": 0}, {"r": True, "n": 1}, {"r": True, "n": 1, "m": "idle", "z": 0},
    [("r", True)],
]


@needs_gcc
def test_the_c_binding_refuses_what_the_c_would_not_accept():
    b = SpecBundle(TINY, "tiny.gr1")
    ok = {"r": True, "n": 1, "m": "idle"}
    for x in BAD_INPUTS:
        names = set()
        for form in FORMS:
            for call in ("reset", "step"):
                c = b.controller(form)
                if call == "step":
                    c.reset(ok)
                try:
                    getattr(c, call)(x)
                except Exception as e:  # the generated Python has its own classes
                    names.add(type(e).__name__)
                else:
                    names.add("accepted")
        assert len(names) == 1 and names != {"accepted"}, (x, names)
