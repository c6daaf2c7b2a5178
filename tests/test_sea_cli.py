"""`specc plan`: the thesis studies as commands (docs/cli.md, docs/sea.md)."""
import json

import pytest

from specc.cli import main


def _json(capsys, argv):
    code = main(argv)
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_plan_json(capsys):
    code, d = _json(capsys, ["plan", "draco", "--json", "--no-check"])
    assert code == 0
    assert d["v_star"] == pytest.approx(1.92174, abs=1e-4)
    assert (d["iterations"], d["converged"], d["compliant"]) == (19, True, True)
    assert d["discretization"] == "thesis-code" and d["time_s"] > 0
    assert set(d["time_phases_s"]) == {"setup", "linearize", "update", "solve"}
    assert len(d["log"]) == 19 and d["log"][-1]["error"] < 1e-3
    assert d["consistency"] == []


def test_rigid_plan_is_checked_on_both_actuators(capsys):
    code, d = _json(capsys, ["plan", "draco", "--rigid", "--json"])
    assert code == 0 and d["compliant"] is False
    assert d["v_star"] == pytest.approx(1.65364, abs=1e-4) and d["iterations"] == 25
    models = [(r["plan"], r["model"]) for r in d["consistency"]]
    assert models == [("rigid", "rigid"), ("rigid", "compliant")]
    own, other = d["consistency"]
    assert other["velocity_error"] > own["velocity_error"]


def test_text_report_and_progress(capsys):
    assert main(["plan", "draco", "--discretization", "zoh"]) == 0
    cap = capsys.readouterr()
    assert "iter  25" in cap.err                       # the iteration log, on stderr
    assert "V*           1.78" in cap.out              # exact ZOH: 1.783 m/s (sea-slp.md 1.5)
    assert "compliant plan on the compliant robot" in cap.out
    assert "HiGHS" not in cap.out                      # the solver's banner is kept off stdout


def test_zero_input_test(capsys):
    code, d = _json(capsys, ["plan", "draco", "--zero-input-test", "--json"])
    assert code == 0 and d["converged"]
    assert d["dt"] == 0.0095 and d["pseudo_mass"] == 580
    assert 0 < d["energy_fluctuation"] < 0.03
    assert d["continuous_energy_fluctuation"] < 1e-6
    assert "fluctuation" in d["energy_definition"]


def test_plots(tmp_path, capsys):
    code, d = _json(capsys, ["plan", "draco", "--json", "--no-check", "--plot", str(tmp_path)])
    assert code == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["fig2_4_convergence.png", "fig2_5_deflection_current.png",
                     "fig2_5c_z_iterations.png", "fig2_7_com_velocity.png",
                     "fig2_9_pseudo_mass.png"]
    assert all((tmp_path / n).stat().st_size > 10_000 for n in names)
    assert sorted(d["figures"]) == sorted(str(tmp_path / n) for n in names)


@pytest.mark.parametrize("argv, message", [
    (["--max-iterations", "0"], "--max-iterations must be at least 1"),
    (["--dt", "0.01"], "--dt goes with --zero-input-test"),
    (["--zero-input-test", "--rigid"], "does not take --rigid"),
    (["--zero-input-test", "--dt", "-1"], "--dt must be positive"),
    (["--pseudo-mass", "-5"], "--pseudo-mass must be >= 0"),
    (["--backend", "gurobi"], "--backend 'gurobi'"),
])
def test_bad_options(capsys, argv, message):
    assert main(["plan", "draco", *argv]) == 2
    assert message in capsys.readouterr().err


def test_unknown_choice_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        main(["plan", "draco", "--discretization", "euler"])
    assert e.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_plot_onto_a_file(tmp_path, capsys):
    f = tmp_path / "x.png"
    f.write_text("")
    assert main(["plan", "draco", "--plot", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err



def test_p170(capsys):
    code, d = _json(capsys, ["plan", "p170", "--rigid", "--json"])
    assert code == 0 and d["robot"] == "p170" and d["discretization"] == "zoh"
    own, on_compliant = d["consistency"]
    # thesis Table 2.7: the rigid plan misses its final velocity on the compliant actuator
    assert on_compliant["velocity_error"] > own["velocity_error"]
