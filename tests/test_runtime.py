"""The runtime executor (runtime/executor.py), traces and replay (specc run, specc replay).

- every controller form (interpreted, generated Python, generated C) gives the same
  trace for the same plant seed (all fields but `memory`, which is form-dependent);
- hand-made runs that break each assumption and each guarantee of the HSR spec are
  flagged with the property's name and the step;
- the three policies after an assumption violation do what docs/runtime.md says;
- a trace written by `specc run` replays, and a tampered one diverges where it was
  changed.
"""
import json
import pathlib
import random

import pytest

from specc.cli import main
from specc.compiler import ir
from specc.cli_run import RandomPlant, replay
from specc.controllers import SpecBundle
from specc.runtime import Executor, TraceWriter, read_trace, run
from specc.runtime.trace import TraceError

ROOT = pathlib.Path(__file__).resolve().parent.parent
HSR = str(ROOT / "examples" / "hsr_delivery.gr1")
ARBITER = str(ROOT / "examples" / "arbiter.gr1")
FORMS = ("interpreted", "python", "c")


@pytest.fixture(scope="module")
def hsr():
    return SpecBundle.from_file(HSR)


@pytest.fixture(scope="module")
def arbiter():
    return SpecBundle.from_file(ARBITER)


def _strip(records):
    return [{k: v for k, v in r.items() if k != "memory"} for r in records]


@pytest.mark.parametrize("which", ["hsr", "arbiter"])
def test_every_form_gives_the_same_trace(which, request):
    b = request.getfixturevalue(which)
    traces = {}
    for form in FORMS:
        res = run(b.controller(form), RandomPlant(b, seed=11), monitor=b.monitor(), steps=60)
        assert res.status == "completed" and res.steps == 60
        assert res.assumption_violations == [] and res.guarantee_violations == []
        traces[form] = _strip(res.records)
    assert traces["python"] == traces["interpreted"] == traces["c"]
    other = run(b.controller("python"), RandomPlant(b, seed=12), monitor=b.monitor(), steps=60)
    assert _strip(other.records) != traces["python"]  # the seed matters


# ---- hand-made violations --------------------------------------------------------
class Scripted:
    """A plant that plays given inputs, one per sense()."""

    def __init__(self, inputs):
        self.inputs, self.k, self.clock = list(inputs), 0, 0.0

    def sense(self):
        x = self.inputs[min(self.k, len(self.inputs) - 1)]
        self.k += 1
        return dict(x)

    def act(self, outputs):
        pass

    def tick(self):
        self.clock += 10.0
        return self.clock


class Replaying:
    """A 'controller' that returns given outputs (a hand-written, buggy one)."""

    def __init__(self, outputs, schema):
        self.outputs, self.k, self.schema = list(outputs), 0, schema

    def reset(self, inputs):
        self.k = 1
        return dict(self.outputs[0])

    def step(self, inputs):
        y = self.outputs[self.k]
        self.k += 1
        return dict(y)


def _legal_run(b, seed, length):
    """(inputs, outputs) of a legal closed-loop run of `length` steps after reset."""
    plant = RandomPlant(b, seed=seed)
    res = run(b.controller("python"), plant, monitor=b.monitor(), steps=length + 1)
    assert res.status == "completed"
    return [r["inputs"] for r in res.records], [r["outputs"] for r in res.records]


def _properties(b, side, part):
    return sorted({c.name for c in b.game.spec.constraints
                   if c.side == side and c.part == part and not c.monitor})


def _breaking(b, formula, state: dict, nxt: dict | None, owner: str):
    """Next values of `owner`'s variables that break `constraint` from `state`
    (given the other side's next values `nxt`), or None: built on the BDDs, so that
    the monitor's verdict is checked against an independent construction."""
    from specc.compiler.bitblast import Blaster
    g = b.game
    bdd = g.bdd
    u = ~Blaster(bdd, {v.name: v for v in g.variables}).formula(formula)
    u &= g.encode(state) & (g.encode(nxt, primed=True) if nxt else bdd.true)
    mine = [v for v in g.variables if v.owner == owner and not v.monitor]
    bits = [bit for v in mine for bit in v.next_bits]
    keep = set(bits)
    u = bdd.exist([x for v in g.variables for x in v.bits + v.next_bits if x not in keep], u)
    for a in bdd.pick_iter(u, bits):
        vals = g.decode(a, primed=True)
        out = {v.name: vals[v.name] for v in mine}
        if all(x in v.domain() for v, x in zip(mine, out.values())):
            return out
    return None


def _vars(b, formula):
    return [b.game.var(name) for name, _nxt in ir.variables(formula)]


def _step_state(mon, x, y):
    """The full current state of the monitor (public variables and monitors)."""
    return {**x, **y, **mon.monitor_values}


def test_each_assumption_broken_by_hand_is_named(hsr):
    xs, ys = _legal_run(hsr, 5, 80)
    found = {}
    todo = [c for c in hsr.game.spec.constraints
            if c.side == "env" and c.part == "safety" and not c.monitor]
    mon = hsr.monitor()
    assert mon.start({**xs[0], **ys[0]}) == []
    for k in range(1, len(xs)):
        state = _step_state(mon, xs[k - 1], ys[k - 1])
        for c in todo:
            if c.name in found:
                continue
            bad = _breaking(hsr, c.formula, state, None, "env")
            if bad is None:
                continue  # this constraint cannot be broken from this state
            ev = mon.inputs(bad)
            names = {e.prop.name for e in ev}
            if c.name in names:
                assert all(e.step == k and e.kind == "assumption" for e in ev)
                found[c.name] = k
        assert mon.inputs(xs[k]) == []  # back on the legal run
        mon.outputs(ys[k])
    # constraints about the current state only (tries_at_rest, idle_waits, busy_works)
    # are broken by the state the environment steps into: the next test
    state_only = {"idle_waits", "busy_works", "tries_at_rest"}
    # the human's transition system can only be broken while she waits, i.e. at
    # backlog 0, which a winning controller never lets happen
    state_only.add("human.edges")
    names = {c.name for c in todo}
    assert names - state_only <= set(found), names - state_only - set(found)
    # and the executor reports one of them at its step, then stops (policy stop)
    name, k = sorted(found.items())[0]
    mon2 = hsr.monitor()
    mon2.start({**xs[0], **ys[0]})
    for j in range(1, k):
        mon2.inputs(xs[j])
        mon2.outputs(ys[j])
    c = next(c for c in todo if c.name == name)
    bad = _breaking(hsr, c.formula, _step_state(mon2, xs[k - 1], ys[k - 1]), None, "env")
    res = run(Replaying(ys, hsr.schema), Scripted(xs[:k] + [bad]), monitor=hsr.monitor(),
              policy="stop", steps=k + 5)
    assert res.status == "stopped"
    assert any(e["property"] == name and e["step"] == k for e in res.assumption_violations)


def test_state_assumptions_are_flagged_on_the_state(hsr):
    # tries_at_rest reads the current state only (`RS != 0 -> tries = 0 & !S`): a
    # drop-off success reported away from the Inventory Station breaks it in the
    # state it makes, which the executor reports at that step
    xs, ys = _legal_run(hsr, 5, 8)
    k = next(k for k in range(2, 8) if ys[k]["RS"] != 0 and ys[k - 1]["RS"] != 0)
    bad = [dict(x) for x in xs[:k + 1]]
    bad[k]["S"] = True
    res = run(Replaying(ys, hsr.schema), Scripted(bad), monitor=hsr.monitor(),
              policy="stop", steps=k + 1)
    hits = [e for e in res.assumption_violations if e["property"] == "tries_at_rest"]
    assert hits and hits[0]["step"] == k and hits[0]["line"] > 0


def test_each_guarantee_broken_by_hand_is_named(hsr):
    xs, ys = _legal_run(hsr, 9, 80)
    todo = [c for c in hsr.game.spec.constraints
            if c.side == "sys" and c.part in ("safety", "init") and not c.monitor]
    found = {}
    for c in todo:
        if c.part == "init":
            g = hsr.game
            from specc.compiler.bitblast import Blaster
            u = ~Blaster(g.bdd, {v.name: v for v in g.variables}).formula(c.formula)
            u &= g.encode(xs[0])
            outs = [v for v in g.variables if v.owner == "sys" and not v.monitor]
            keep = {b for v in outs for b in v.bits}
            u = g.bdd.exist([x for v in g.variables for x in v.bits + v.next_bits
                             if x not in keep], u)
            bad0 = next(({v.name: g.decode(a)[v.name] for v in outs}
                         for a in g.bdd.pick_iter(u, [b for v in outs for b in v.bits])
                         if all(g.decode(a)[v.name] in v.domain() for v in outs)), None)
            if bad0 is None:
                continue
            res = run(Replaying([bad0] + ys[1:], hsr.schema), Scripted(xs),
                      monitor=hsr.monitor(), policy="stop", steps=1)
            hits = [e for e in res.guarantee_violations if e["property"] == c.name]
            if hits:
                assert hits[0]["step"] == 0
                found[c.name] = 0
            continue
        mon = hsr.monitor()
        mon.start({**xs[0], **ys[0]})
        for k in range(1, len(xs)):
            state = _step_state(mon, xs[k - 1], ys[k - 1])
            bad = _breaking(hsr, c.formula, state, xs[k], "sys")
            if bad is None and all(v.owner == "env" for v in _vars(hsr, c.formula)):
                # a guarantee about inputs only (never_idle: BL > 0) is broken by the
                # state the inputs make (the controller let the backlog run out); such
                # inputs break assumptions too here, so the executor would stop first:
                # check the monitor's verdict on that state directly
                bad_x = _breaking(hsr, ir.shift_next(c.formula), state, None, "env")
                if bad_x is not None:
                    mon.inputs(bad_x)
                    hits = [e for e in mon.outputs(ys[k]) if e.prop.name == c.name]
                    assert hits and hits[0].step == k and hits[0].kind == "guarantee"
                    found[c.name] = k
                    break
            if bad is not None:
                res = run(Replaying(ys[:k] + [bad] + ys[k + 1:], hsr.schema), Scripted(xs),
                          monitor=hsr.monitor(), policy="stop", steps=k + 1)
                hits = [e for e in res.guarantee_violations if e["property"] == c.name]
                assert hits and hits[0]["step"] == k and hits[0]["kind"] == "guarantee", c.name
                found[c.name] = k
                break
            mon.inputs(xs[k])
            mon.outputs(ys[k])
    assert {c.name for c in todo} == set(found), {c.name for c in todo} - set(found)


# ---- policies ----------------------------------------------------------------------
def test_policy_stop_hold_recover(hsr):
    # find a legal run in which O[2] is false at step 3 and setting it true there is
    # legal; then keep it true at step 4: d2_moves_on is broken at step 4
    for seed in range(40):
        xs, ys = _legal_run(hsr, seed, 8)
        mon = hsr.monitor()
        mon.start({**xs[0], **ys[0]})
        for k in range(1, 3):
            mon.inputs(xs[k])
            mon.outputs(ys[k])
        x3 = {**xs[3], "O[2]": True}
        if mon.inputs(x3) == [] and not ys[2]["heading[2]"]:
            break
    else:
        pytest.fail("no run found to break d2_moves_on in")
    ctl = hsr.controller("interpreted")
    y = ctl.reset(xs[0])
    for k in range(1, 3):
        ctl.step(xs[k])
    y3 = ctl.step(x3)
    bad = {**xs[4], "O[2]": True}
    script = xs[:3] + [x3, bad]

    res = run(hsr.controller("python"), Scripted(script), monitor=hsr.monitor(),
              policy="stop", steps=10)
    assert res.status == "stopped" and res.records[-1]["action"] == "stop"
    assert [e["property"] for e in res.assumption_violations] == ["d2_moves_on[2]"]
    assert res.assumption_violations[0]["step"] == 4

    # hold: the same bad inputs again and again, then stop after max_hold refusals
    res = run(hsr.controller("python"), Scripted(script), monitor=hsr.monitor(),
              policy="hold", steps=10, max_hold=3)
    assert [r["action"] for r in res.records[4:]] == ["hold"] * 4
    assert all(r["outputs"] == res.records[3]["outputs"] for r in res.records[4:])
    assert res.status == "stopped" and "refused" in res.reason

    # hold, and the world recovers: the run goes on from the same controller state
    legal_after = {**bad, "O[2]": False}
    res = run(hsr.controller("python"), Scripted(script + [legal_after] * 1), monitor=hsr.monitor(),
              policy="hold", steps=6)
    actions = [r["action"] for r in res.records]
    assert actions[4] == "hold" and actions[5] == "step"

    # recover: the interpreted strategy resumes from a winning state with the bad inputs
    # (here the robot had announced its move to 4, so the resumed state has it at 4)
    res = run(hsr.controller("interpreted"), Scripted(script), monitor=hsr.monitor(),
              policy="recover", steps=5)
    assert res.records[4]["action"] == "recover" and res.recoveries == 1
    resumed = res.records[4]["outputs"]
    assert resumed["RS"] == 4 and res.records[3]["outputs"]["heading[4]"]
    check = hsr.monitor()
    assert check.start({**bad, **resumed}, initial=False) == []
    assert res.guarantee_violations == []
    # a form that cannot resume falls back to hold
    res = run(hsr.controller("c"), Scripted(script), monitor=hsr.monitor(),
              policy="recover", steps=6, max_hold=2)
    assert res.records[4]["action"] == "hold" and res.recoveries == 0


def test_controller_refusing_legal_inputs_is_a_guarantee_violation(arbiter):
    class Refuses:
        schema = arbiter.schema

        def __init__(self):
            self.inner = arbiter.controller("python")
            self.k = 0

        def reset(self, x):
            return self.inner.reset(x)

        def step(self, x):
            self.k += 1
            if self.k == 3:
                from specc.synth.contract import AssumptionViolation
                raise AssumptionViolation("no")
            return self.inner.step(x)

    res = run(Refuses(), RandomPlant(arbiter, seed=1), monitor=arbiter.monitor(), steps=10)
    assert res.status == "stopped"
    assert res.guarantee_violations[0]["property"] == "controller refused legal inputs"
    assert res.guarantee_violations[0]["step"] == 3


def test_bad_policy_and_plant_are_refused(arbiter):
    from specc import SpeccError
    with pytest.raises(SpeccError, match="unknown policy"):
        Executor(arbiter.controller(), RandomPlant(arbiter), policy="pray")
    with pytest.raises(SpeccError, match="sense"):
        Executor(arbiter.controller(), object())


# ---- traces and replay -------------------------------------------------------------
def test_trace_round_trip_and_replay(tmp_path, arbiter, capsys):
    out = tmp_path / "t.jsonl"
    assert main(["run", ARBITER, "--plant", "random", "--steps", "60", "--seed", "4",
                 "--trace", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["steps"] == 60 and summary["guarantee_violations"] == []
    t = read_trace(out.read_text().splitlines(), str(out))
    header, records = t.header, t.records
    assert t.end == {"end": True, "records": 60, "steps": 60, "status": "completed",
                     "reason": ""}
    assert header["spec"] == ARBITER and header["controller"] == "python"
    assert len(records) == 60 and records[0]["action"] == "reset"
    for form in FORMS:
        assert main(["replay", str(out), "--controller-form", form]) == 0
    assert replay(arbiter.controller("c"), records)["divergence"] is None
    # tamper with step 17's outputs: the replay finds exactly that step
    lines = out.read_text().splitlines()
    rec = json.loads(lines[18])
    assert rec["step"] == 17
    name = sorted(rec["outputs"])[0]
    rec["outputs"][name] = not rec["outputs"][name]
    lines[18] = json.dumps(rec)
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["replay", str(bad), "--json"]) == 1
    d = json.loads(capsys.readouterr().out)["divergence"]
    assert d["step"] == 17 and name in d["what"]


def test_same_seed_same_trace_file(tmp_path):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    for p in (a, b):
        assert main(["run", ARBITER, "--plant", "random", "--steps", "30", "--seed", "2",
                     "--trace", str(p)]) == 0
    assert a.read_text() == b.read_text()


@pytest.mark.parametrize("text,match", [
    ("", "empty trace"),
    ("not json\n", "not JSON"),
    ('{"x": 1}\n', "not a specc trace"),
    ('{"specc_trace": 1}\n{"step": 0}\n', "needs 'action'"),
])
def test_bad_traces_are_located(text, match):
    with pytest.raises(TraceError, match=match):
        read_trace(text.splitlines(), "t.jsonl")


def test_cli_errors_exit_2(tmp_path, capsys):
    p = tmp_path / "t.jsonl"
    p.write_text("garbage\n")
    assert main(["replay", str(p)]) == 2
    assert "t.jsonl:1: not JSON" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "missing.jsonl")]) == 2
    assert main(["run", ARBITER, "--plant", "random", "--steps", "0"]) == 2
    assert main(["run", ARBITER, "--plant", "random", "--trace", str(tmp_path / "no" / "x")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err


def test_trace_writer_header():
    import io
    buf = io.StringIO()
    w = TraceWriter(buf, {"spec": "s.gr1"})
    w.write({"step": 0, "action": "reset", "inputs": {}})
    t = read_trace(buf.getvalue().splitlines())
    assert t.header["spec"] == "s.gr1" and t.records == [{"step": 0, "action": "reset",
                                                          "inputs": {}}]
    assert t.end is None and t.cut_off == "<trace>: the trace ends without its end record: " \
        "cut off after step 0"
    w.end(1, "completed")
    assert read_trace(buf.getvalue().splitlines()).cut_off is None


def test_cli_run_exit_codes(capsys):
    # a plant for another spec is a configuration error, not an assumption violation
    assert main(["run", ARBITER, "--plant", "hsr-sim"]) == 2
    assert "does not give the input(s) r[1]" in capsys.readouterr().err
    # an unrealizable spec has no controller to run
    assert main(["run", HSR, "-D", "BL_INIT_LO=8", "-D", "BL_INIT_HI=8", "--plant",
                 "hsr-sim"]) == 1
    assert "unrealizable" in capsys.readouterr().err
    assert main(["run", HSR, "--plant", "hsr-sim", "--breaks", "40%"]) == 2
    assert "expected P%:DURATION" in capsys.readouterr().err
    # a guarantee broken by a run: exit 1 (policy stop after a broken assumption too)
    assert main(["run", HSR, "--plant", "hsr-sim", "--obstacle-rate", "0.3", "--policy",
                 "stop", "--minutes", "10", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "stopped" and out["assumption_violations"]
    assert {"steps", "deliveries", "dropoffs", "dropoff_retries", "backlog_min",
            "backlog_max", "assumption_violations", "guarantee_violations"} <= set(out)


def test_every_form_gives_the_same_hsr_shift(hsr):
    """The simulated work cell (obstacles, a break) with each controller form: the
    same plant seed gives the same trace, event for event."""
    from specc.runtime.hsr_sim import make_hsr_plant, parse_breaks
    traces = {}
    for form in FORMS:
        plant = make_hsr_plant(hsr.game.spec.consts, seed=3, breaks=parse_breaks("40%:180"))
        res = run(hsr.controller(form), plant, monitor=hsr.monitor(), policy="hold",
                  until=15 * 60)
        assert res.status == "completed" and res.guarantee_violations == []
        traces[form] = _strip(res.records)
    assert traces["interpreted"] == traces["python"] == traces["c"]
    assert len(traces["c"]) > 40
