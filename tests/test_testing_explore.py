"""`specc.testing.explore`: the closed loop walked breadth first (testing/explore.py)."""
from __future__ import annotations

import pathlib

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
    assert "every reachable state expanded" in out and "explored transitions" in out
    assert main(["test", spec, "--controller", f"{ok}:make", "--explore", "-1"]) == 2
