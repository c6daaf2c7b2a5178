"""`specc.testing.explore`: the closed loop walked breadth first (testing/explore.py)."""
from __future__ import annotations

import pathlib
import runpy

import pytest

from specc.cli import main
from specc.controllers import SpecBundle
from specc.testing import CounterexampleError, explore

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def hsr():
    return SpecBundle.from_file(str(ROOT / "examples" / "hsr_delivery.gr1"))


@pytest.mark.parametrize("name", ["arbiter.gr1", "grid_robot.gr1", "until.gr1"])
def test_synthesized_controllers_pass_everywhere(name):
    b = SpecBundle.from_file(str(ROOT / "examples" / name))
    for form in ("python", "c"):
        ex = explore(b, lambda: b.controller(form))
        assert ex.complete and ex.exact and ex.states > 1 and ex.transitions >= ex.states


def test_hsr_controller_passes_every_reachable_transition(hsr):
    # the whole closed loop: every legal input in every reachable state, including the
    # states where the environment is left without a move (the game asks nothing of
    # the system there, e.g. `never_idle` on a state with BL = 0 it cannot leave)
    ex = explore(hsr, lambda: hsr.controller("python"))
    assert ex.complete and ex.exact
    assert ex.states > 1000
    assert ex.transitions > 50000 and ex.dead_ends > 0


class LateAtOneState:
    """The synthesized controller, except that in one rare situation (a drop-off
    retry with BL exactly 12) it keeps its hand full one step too long."""

    def __init__(self, b):
        self.inner = b.controller("python")

    def reset(self, x):
        return self.inner.reset(x)

    def step(self, x):
        y = self.inner.step(x)
        if x["tries"] == 2 and x["BL"] == 12:
            y = dict(y, HF=not y["HF"])
        return y


def test_a_rare_bug_is_found_with_a_shortest_trace(hsr):
    with pytest.raises(CounterexampleError) as err:
        explore(hsr, lambda: LateAtOneState(hsr), memory=lambda c: c.inner.state)
    e = err.value
    last = e.trace.inputs[-1]
    assert last["tries"] == 2 and last["BL"] == 12
    assert "HF" in str(e) or "unload" in str(e) or "keep_load" in str(e)
    del e, err  # no traceback kept alive (it holds BDD managers)


def test_the_bound_is_kept(hsr):
    ex = explore(hsr, lambda: hsr.controller("python"), max_transitions=300)
    assert not ex.complete and ex.transitions == 300


def test_cli_explore(capsys, tmp_path):
    ok = tmp_path / "ok.py"
    ok.write_text("from specc.controllers import SpecBundle\n"
                  f"_b = SpecBundle.from_file({str(ROOT / 'examples' / 'arbiter.gr1')!r})\n"
                  "def make():\n    return _b.controller('python')\n")
    spec = str(ROOT / "examples" / "arbiter.gr1")
    assert main(["test", spec, "--controller", f"{ok}:make", "--examples", "5",
                 "--explore", "10000"]) == 0
    out = capsys.readouterr().out
    assert "complete: every reachable state expanded" in out and "fair cycle" in out
    assert "explored transitions" in out
    assert main(["test", spec, "--controller", f"{ok}:make", "--explore", "-1"]) == 2


# ---- liveness: fair cycles that miss a guarantee's goal ---------------------------------

GREEDY = ROOT / "tests" / "data" / "greedy_arbiter.py"  # safe, but it starves client 2


def _greedy():
    return runpy.run_path(str(GREEDY))["Greedy"]


@pytest.fixture(scope="module")
def arbiter():
    return SpecBundle.from_file(str(ROOT / "examples" / "arbiter.gr1"))


@pytest.mark.parametrize("memory", [None, lambda c: None], ids=["hidden", "exact"])
def test_explore_finds_the_greedy_arbiters_unfair_cycle(arbiter, memory):
    """No safety violation anywhere, but a fair cycle (the arbiter has no environment goal:
    every cycle is fair) on which client 2 asks for ever and is never served."""
    with pytest.raises(CounterexampleError) as err:
        explore(arbiter, _greedy(), memory=memory)
    e = err.value
    assert e.reason == "liveness" and e.prop.name == "resp[2]"
    tr = e.trace
    # the shortest lasso: reset with r[1], r[2] asking, one step in which g[1] is granted
    # (client 2 now waits), then a loop of one step that repeats that state
    assert tr.loop_start == 1 and len(tr) == 3 and tr.fair
    assert tr.inputs[1]["r[1]"] and tr.inputs[1]["r[2]"] and tr.inputs[2] == tr.inputs[1]
    assert tr.outputs[2] == {"g[1]": True, "g[2]": False, "g[3]": False}
    text = e.render()
    assert "arbiter.gr1:32:" in text and "guarantee `resp[2]` [justice]" in text
    assert "\n+ " in text and "\n| " in text  # the loop's rows are marked
    del e, err


def test_explore_reports_liveness_as_checked(arbiter):
    ex = explore(arbiter, lambda: arbiter.controller("python"))
    assert ex.complete and ex.expanded and ex.exact and ex.unconfirmed == 0
    assert "complete" in ex.summary() and "liveness" in ex.summary()
    hidden = explore(arbiter, lambda: _Memoryless(arbiter))
    assert hidden.expanded and not hidden.exact and not hidden.complete
    assert "complete" not in hidden.summary().replace("not complete", "")
    cut = explore(arbiter, lambda: arbiter.controller("python"), max_transitions=20)
    assert not cut.expanded and not cut.complete and "not complete" in cut.summary()


class _Memoryless:
    """The synthesized controller with its memory hidden from the probe."""

    def __init__(self, b):
        self._inner = b.controller("python")

    def reset(self, x):
        return self._inner.reset(x)

    def step(self, x):
        return self._inner.step(x)


def test_cli_explore_fails_the_greedy_arbiter(capsys):
    spec = str(ROOT / "examples" / "arbiter.gr1")
    code = main(["test", spec, "--controller", f"{GREEDY}:Greedy", "--explore", "10000"])
    out = capsys.readouterr().out
    assert code == 1, out
    assert "explore     COUNTEREXAMPLE" in out and "fair cycle" in out
    assert "guarantee `resp[2]` [justice]" in out and "arbiter.gr1:32:" in out
    assert "verdict     FAILED (exploration: liveness)" in out
    rows = [line for line in out.splitlines() if line[:1] in "+|" and "|" in line[2:]]
    assert len(rows) == 2  # the loop: its first state (+) and one repeating step (|)


class _WaitsForTheDoor:
    """Grid robot: walks to the door cell's west neighbour and stays there for ever,
    whatever the door does (safe: it never enters a closed door)."""

    def __init__(self):
        self.pos = 0

    @property
    def state(self):
        return {"pos": self.pos}

    def reset(self, x):
        self.pos = 0
        return {"pos": 0}

    def step(self, x):
        self.pos = min(self.pos + 1, 1)
        return {"pos": self.pos}


def test_an_unfair_loop_meets_every_environment_goal():
    b = SpecBundle.from_file(str(ROOT / "examples" / "grid_robot.gr1"))
    with pytest.raises(CounterexampleError) as err:
        explore(b, _WaitsForTheDoor)
    e = err.value
    tr = e.trace
    assert e.reason == "liveness" and e.prop.name == "visit_a" and tr.fair  # (and visit_b)
    # the loop lets the door open and close (the assumption's goal holds on it), and it
    # is no longer than that needs
    doors = {tr.inputs[k]["door"] for k in range(tr.loop_start + 1, len(tr))}
    assert "open" in doors and len(tr) - 1 - tr.loop_start <= 2
    del e, err
