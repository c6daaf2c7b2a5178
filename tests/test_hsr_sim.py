"""The simulated HSR work cell (runtime/hsr_sim.py, runtime/hsr_world.py, runtime/plot.py).

- the thesis's three experiments (3.4.3) in simulation: 30-minute shifts from 40 %
  (with a 3-minute break), 30 % and 86.7 %: BL stays in (0, 26] at every step,
  drop-offs happen repeatedly, and the monitor reports no event at all (the plant
  keeps every assumption by construction), for many seeds;
- the robustness mode breaks only the obstacle assumptions; the monitor names each
  break with its step, and the stop, hold and recover policies do what docs/runtime.md
  says;
- breaks stop the planner; the 35 s drop-off time-out gives a second try;
- the same seed gives the same trace; the figure is drawn from a run or a trace;
- a plant with a timing outside the spec's bounds is caught by the monitor (the
  tests above can fail).
"""
import io
import json
import pathlib

import pytest

from specc.cli import main
from specc.controllers import SpecBundle
from specc.runtime import (Break, HSRSimError, HSRSimulation, TraceWriter, make_hsr_plant,
                           parse_breaks, read_trace, run)
from specc.runtime.hsr_world import Timing, Worker
from specc.runtime.plot import hsr_series, plot_hsr

ROOT = pathlib.Path(__file__).resolve().parent.parent
HSR = str(ROOT / "examples" / "hsr_delivery.gr1")
SHIFT = 30 * 60.0


@pytest.fixture(scope="module")
def hsr():
    return SpecBundle.from_file(HSR)


@pytest.fixture(scope="module")
def consts(hsr):
    return dict(hsr.game.spec.consts)


def shift(hsr, consts, *, backlog, seed, breaks="", rate=0.0, policy="stop",
          form="python", until=SHIFT, **kw):
    plant = make_hsr_plant(consts, seed=seed, backlog_init=backlog, breaks=parse_breaks(breaks),
                           obstacle_rate=rate, **kw)
    res = run(hsr.controller(form), plant, monitor=hsr.monitor(), policy=policy, until=until)
    return plant, res


def _steps(res):
    return [r for r in res.records if r["action"] in ("reset", "step", "recover")]


# ---- the thesis's experiments ---------------------------------------------------------
EXPERIMENTS = [(40.0, "t=900:180"), (30.0, ""), (86.7, "")]


@pytest.mark.parametrize("backlog,breaks", EXPERIMENTS)
@pytest.mark.parametrize("seed", range(8))
def test_thesis_shift_keeps_every_property(hsr, consts, backlog, breaks, seed):
    plant, res = shift(hsr, consts, backlog=backlog, seed=seed, breaks=breaks)
    assert res.status == "completed" and res.sim_time > SHIFT - 60  # the last record starts the last step
    assert res.assumption_violations == [] and res.guarantee_violations == []
    bls = [r["inputs"]["BL"] for r in _steps(res)]
    assert bls[0] == round(backlog * 30 / 100)
    assert all(0 < b <= consts["BL_SAFE"] for b in bls)
    m = res.plant_metrics
    assert m["dropoffs"] >= 5 and m["deliveries"] >= 5
    assert m["backlog_min"] == min(bls) and m["backlog_max"] == max(bls)
    # every drop-off at the Inventory Station, every delivery at the workstation
    outs = [r["outputs"] for r in _steps(res)]
    assert sum(1 for o in outs if o["refill"] > 0) in (m["deliveries"], m["deliveries"] + 1)
    if breaks:
        assert m["breaks"] == 1 and m["break_s"] == 180.0


def test_initial_backlog_of_each_experiment(hsr, consts):
    for pct, units in ((30, 9), (40, 12), (86.7, 26)):
        assert make_hsr_plant(consts, backlog_init=pct).sense()["BL"] == units
    assert make_hsr_plant(consts).sense()["BL"] == consts["BL_INIT_LO"]


def test_break_pauses_worker_and_planner(hsr, consts):
    plant, res = shift(hsr, consts, backlog=86.7, seed=5, breaks="40%:180")
    start = next(e for e in plant.log if e["type"] == "break_start")
    end = next(e for e in plant.log if e["type"] == "break_end")
    assert start["backlog"] <= 12 and end["t"] - start["t"] == 180.0
    times = [r["time"] for r in res.records]
    assert not any(start["t"] < t < end["t"] for t in times)  # no decision during the break
    after = next(r for r in res.records if r["time"] >= end["t"])
    assert after["time"] == end["t"] and after["inputs"]["BL"] == start["backlog"]
    # the backlog first dropped to 40 % from above: the 86.7 % start did not trigger it
    assert start["t"] > 0


def test_failed_first_try_times_out_at_35_s_and_the_second_succeeds(hsr, consts):
    for seed in range(20):
        plant, res = shift(hsr, consts, backlog=40, seed=seed, until=900)
        fails = [e for e in plant.log if e["type"] == "dropoff_try" and not e["success"]
                 and e["t"] < 800]
        if fails:
            break
    else:
        pytest.fail("no failed first try in 20 seeds")
    f = fails[0]
    recs = _steps(res)
    i = max(k for k, r in enumerate(recs) if r["time"] <= f["t"])  # the step of the try
    assert f["t"] - recs[i]["time"] == pytest.approx(35.0, abs=1e-3)  # events in ms
    nxt, then = recs[i + 1]["inputs"], recs[i + 2]["inputs"]
    assert (nxt["tries"], nxt["S"]) == (1, False) and (then["tries"], then["S"]) == (2, True)
    second = [e for e in plant.log if e["type"] == "dropoff_try" and e["t"] > f["t"]][0]
    assert second["try"] == 2 and second["success"] and second["units"] == f["units"] > 0


def test_same_seed_same_trace(hsr, consts):
    a = shift(hsr, consts, backlog=40, seed=7, breaks="t=300:60", rate=0.1, policy="hold")[1]
    b = shift(hsr, consts, backlog=40, seed=7, breaks="t=300:60", rate=0.1, policy="hold")[1]
    c = shift(hsr, consts, backlog=40, seed=8, breaks="t=300:60", rate=0.1, policy="hold")[1]
    assert a.records == b.records and a.records != c.records
    json.dumps(a.records)  # plant events are JSON


# ---- robustness mode ----------------------------------------------------------------
def _injected(plant):
    return [e for e in plant.log if e["type"] == "violation"]


def test_robustness_stop_names_the_assumption_and_step(hsr, consts):
    for seed in range(10):
        plant, res = shift(hsr, consts, backlog=40, seed=seed, rate=0.2)
        assert res.status == "stopped"
        (ev,) = res.assumption_violations
        inj = _injected(plant)
        assert len(inj) == 1
        assert ev["property"] == f"{inj[0]['assumption']}[{inj[0]['position']}]"
        assert ev["step"] == res.records[-1]["step"] and res.records[-1]["action"] == "stop"
        assert res.guarantee_violations == []


def test_robustness_breaks_only_obstacle_assumptions_and_hold_recovers(hsr, consts):
    kinds = set()
    for seed in range(6):
        plant, res = shift(hsr, consts, backlog=40, seed=seed, rate=0.15, policy="hold")
        assert res.status == "completed" and res.guarantee_violations == []
        inj = _injected(plant)
        assert inj and len(res.assumption_violations) == len(inj) == res.holds
        assert all(e["property"].split("[")[0] in ("d1_not_in_the_way", "d2_moves_on")
                   for e in res.assumption_violations)
        kinds |= {e["assumption"] for e in inj}
        recs = res.records
        for k, r in enumerate(recs):  # one hold per break, then the inputs are legal again
            if r["action"] == "hold":
                assert r["events"] and recs[k + 1]["action"] == "step"
                assert recs[k + 1]["events"] == []
        assert all(0 < r["inputs"]["BL"] <= 26 for r in _steps(res))
    assert kinds == {"d1_not_in_the_way", "d2_moves_on"}


def test_robustness_recover_resumes(hsr, consts):
    plant, res = shift(hsr, consts, backlog=40, seed=3, rate=0.3, policy="recover",
                       form="interpreted", until=600)
    first = res.assumption_violations[0]
    rec = next(r for r in res.records if r["step"] == first["step"])
    assert rec["action"] == "recover" and res.recoveries >= 1
    assert first["property"].startswith(("d1_not_in_the_way", "d2_moves_on"))


# ---- options -------------------------------------------------------------------------
def test_parse_breaks():
    assert parse_breaks("40%:180, t=600:3min,t=1.5m:90s") == [
        Break(180.0, at_percent=40.0), Break(180.0, at_time=600.0), Break(90.0, at_time=90.0)]
    assert parse_breaks("") == []
    for bad in ("40%", "40:180", "x%:10", "t=ten:5", "40%:-3", "120%:10", "40%:0", "t=5:abc"):
        with pytest.raises(HSRSimError):
            parse_breaks(bad)
    with pytest.raises(ValueError, match="P%:DURATION"):
        parse_breaks("180")


def test_bad_options(consts):
    with pytest.raises(HSRSimError, match="rate"):
        make_hsr_plant(consts, obstacle_rate=1.5)
    with pytest.raises(HSRSimError, match="N >= 3"):
        HSRSimulation({**consts, "N": 2})
    with pytest.raises(HSRSimError, match="V1_MAX"):  # travel does not fit one unit
        HSRSimulation({**consts, "V1_MAX": 1})
    with pytest.raises(HSRSimError, match="V2_MAX"):
        HSRSimulation({**consts, "V2_MAX": 3})
    with pytest.raises(HSRSimError, match="0..100"):
        make_hsr_plant(consts, backlog_init=140)
    with pytest.raises(HSRSimError, match="ask_to_move"):
        HSRSimulation(consts, timing=Timing(ask_to_move=(1.0, 6.0)))
    with pytest.raises(HSRSimError, match="before sense"):
        HSRSimulation(consts).act({"RS": 1})


def test_worker_units_every_t_d():
    w = Worker(5, 30)
    assert [t for t, _ in w.work(0.0, 25.0)] == [10.0, 20.0]
    assert [t for t, _ in w.work(25.0, 5.0)] == [30.0]  # the phase is kept
    assert (w.backlog, w.completed) == (2, 3)
    assert [bl for _, bl in w.work(30.0, 100.0)] == [1, 0] and w.idle_s == pytest.approx(80.0)
    assert w.receive(200.0, 40) == 30  # saturates at BL_MAX


# ---- the checks can fail ---------------------------------------------------------------
class TooSlow(HSRSimulation):
    """A cell whose travel takes up to 35 s: more than V1_MAX units of work per step."""

    def _check_budgets(self):
        pass


def test_a_plant_outside_the_bounds_is_caught(hsr, consts):
    plant = TooSlow(consts, seed=1, backlog_init=40, timing=Timing(travel=(25.0, 35.0)))
    res = run(hsr.controller("python"), plant, monitor=hsr.monitor(), until=SHIFT)
    assert res.status == "stopped"
    assert res.assumption_violations[0]["property"] == "d6_v1_travel"


# ---- the figure and the CLI ------------------------------------------------------------
def test_plot_from_run_and_from_trace(hsr, consts, tmp_path):
    plant, res = shift(hsr, consts, backlog=40, seed=2, breaks="t=600:180", rate=0.05,
                       policy="hold")
    buf = io.StringIO()
    TraceWriter(buf, {"plant": "hsr-sim"}).write_all(res.records)
    back = read_trace(buf.getvalue().splitlines()).records
    s = hsr_series(res)
    assert hsr_series(back) == s
    assert s["breaks"] == [(next(e["t"] for e in plant.log if e["type"] == "break_start"),
                            next(e["t"] for e in plant.log if e["type"] == "break_end"))]
    assert len([t for t in s["tries"] if t[2]]) == plant.metrics()["dropoffs"]
    assert {p for _, p in s["position"]} == {0, 1, 2, 3, 4}
    for run_, name in ((res, "run.png"), (back, "trace.png"), (plant, "plant.svg")):
        out = tmp_path / name
        plot_hsr(run_, str(out), title=name)
        assert out.stat().st_size > 10_000


def test_cli_run_hsr_sim(tmp_path, capsys):
    trace, png = tmp_path / "t.jsonl", tmp_path / "f.png"
    code = main(["run", HSR, "--plant", "hsr-sim", "--seed", "4", "--breaks", "40%:180",
                 "--backlog", "86.7", "--trace", str(trace), "--plot", str(png), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out
    for key in ("steps", "deliveries", "dropoffs", "dropoff_retries", "backlog_min",
                "backlog_max", "assumption_violations", "guarantee_violations"):
        assert key in out
    assert out["assumption_violations"] == [] and out["guarantee_violations"] == []
    assert 0 < out["backlog_min"] <= out["backlog_max"] <= 26 and out["breaks"] == 1
    assert png.stat().st_size > 10_000 and trace.read_text().count("\n") == out["steps"] + 2
