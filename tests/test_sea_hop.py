"""The SEA hopper: examples/sea_hop.gr1's synthesized controller against the planner
and the simulated leg, through the runtime's executor (planners/sea/hop_plant.py)."""
import pathlib

import pytest

from specc.planners.sea import ModelError
from specc.planners.sea.hop_plant import SEAHopPlant, make_sea_hop_plant

SPEC = pathlib.Path(__file__).resolve().parent.parent / "examples" / "sea_hop.gr1"


@pytest.fixture(scope="module")
def bundle():
    from specc.controllers import SpecBundle
    return SpecBundle.from_file(str(SPEC))


def _run(bundle, seed, steps=30, **options):
    from specc.runtime.executor import run
    plant = make_sea_hop_plant(dict(bundle.game.spec.consts), seed=seed, **options)
    res = run(bundle.controller("interpreted"), plant, monitor=bundle.monitor(), steps=steps)
    return plant, res


def test_controller_jumps_with_the_simulated_velocity(bundle):
    plant, res = _run(bundle, seed=0)
    assert res.status == "completed"
    assert res.assumption_violations == [] and res.guarantee_violations == []
    assert all(not r["events"] for r in res.records)            # the monitor saw nothing
    modes = [r["outputs"]["mode"] for r in res.records]
    assert plant.jumps >= 3 and modes.count("jump") == plant.jumps
    # the lift-off velocity is the continuous simulation's under the planned currents,
    # not the planner's own V*
    _, report = plant.plan()
    assert plant._plan.converged and plant._plan.v_star == pytest.approx(1.92174, abs=1e-4)
    m = res.summary()
    assert m["liftoff_v_m_s"] == pytest.approx(report.v_com_achieved, abs=1e-6)
    assert m["liftoff_v_m_s"] != pytest.approx(m["planned_v_star_m_s"], abs=1e-3)
    liftoffs = [e for r in res.records for e in r["plant"] if e["type"] == "liftoff"]
    assert len(liftoffs) == plant.jumps
    assert all(e["v_com"] == pytest.approx(report.v_com_achieved, abs=1e-6) for e in liftoffs)
    # flight: ballistic from the start height 0.67 m
    g = plant.robot.links.g
    assert plant.flights[0]["apex_m"] == pytest.approx(0.67 + report.v_com_achieved ** 2 / (2 * g),
                                                       abs=1e-6)
    # the plant clock includes every push-off (0.798 s) and flight
    assert res.sim_time > plant.jumps * (0.798 + plant.flights[0]["flight_s"])


def test_seed_changes_the_operator_not_the_physics(bundle):
    from specc.planners.sea import draco_leg
    from specc.planners.sea.slp import plan
    made = plan(draco_leg(), discretization="thesis-code")    # planned once, shared
    a, ra = _run(bundle, seed=1, steps=20, plan_result=made)
    b, rb = _run(bundle, seed=1, steps=20, plan_result=made)
    c, rc = _run(bundle, seed=7, steps=20, plan_result=made)
    assert a.metrics()["liftoff_v_m_s"] == c.metrics()["liftoff_v_m_s"]
    assert [r["inputs"] for r in ra.records] == [r["inputs"] for r in rb.records]
    assert [r["inputs"] for r in ra.records] != [r["inputs"] for r in rc.records]
    assert ra.guarantee_violations == rc.guarantee_violations == []


def test_plant_rejects_unknown_modes_and_options():
    p = SEAHopPlant()
    with pytest.raises(ModelError, match="modes"):
        p.act({"mode": "fly"})
    with pytest.raises(ModelError, match="go_wait"):
        SEAHopPlant(go_wait=0)
    p.act({"mode": "stand"})
    assert p.tick() == pytest.approx(0.1) and p.sense()["contact"] is True


@pytest.mark.parametrize("defines, code", [([], 0), (["-D", "HOLD_GO=0"], 1)])
def test_spec_verdicts(capsys, defines, code):
    from specc.cli import main
    assert main(["check", str(SPEC), *defines]) == code
