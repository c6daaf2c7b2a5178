"""What `specc run` and `specc plan` tell the user (issue 15, item 5): the figure's title,
the times of synthesis and of the run, the files written, and no solver banner.

The HiGHS banner is written once per process, at the first solver made, so the
banner tests run the CLI in a fresh process and capture its file descriptors 1 and 2.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from specc.cli import main

from conftest import EXAMPLES

HSR = str(EXAMPLES / "hsr_delivery.gr1")
SEA_HOP = str(EXAMPLES / "sea_hop.gr1")


def test_the_plot_has_a_title_and_the_summary_says_what_was_written(tmp_path, capsys,
                                                                    monkeypatch):
    import specc.runtime.plot as plot
    titles = []
    real = plot.plot_hsr

    def recording(run, path, *, title=None):
        titles.append(title)
        return real(run, path, title=title)

    monkeypatch.setattr(plot, "plot_hsr", recording)
    trace, png = tmp_path / "t.jsonl", tmp_path / "p.png"
    assert main(["run", HSR, "--plant", "hsr-sim", "--minutes", "2", "--seed", "3",
                 "--policy", "recover", "--trace", str(trace), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert titles == [f"{HSR}: plant hsr-sim, seed 3, policy recover, controller python"]
    assert png.stat().st_size > 0
    records = sum(1 for line in trace.read_text().splitlines() if '"step"' in line)
    lines = out.splitlines()
    assert f"wrote       {trace} (trace, {records} records)" in lines
    assert f"wrote       {png} (plot)" in lines


def test_the_summary_gives_synthesis_run_and_total_time(capsys):
    assert main(["run", HSR, "--plant", "hsr-sim", "--minutes", "2"]) == 0
    (line,) = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("time ")]
    words = line.split()
    assert words[1] == "synthesis" and words[4] == "run" and words[7] == "total", line
    synth, run, total = float(words[2]), float(words[5].rstrip(",")), float(words[8])
    assert synth > 0 and total >= synth + run - 0.02
    assert main(["run", HSR, "--plant", "hsr-sim", "--minutes", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["synth_s"] > 0 and d["total_s"] >= d["synth_s"] + d["wall_s"] - 0.002
    assert d["trace"] is None and d["plot"] is None


# (one SLP iteration does not converge: exit 1, after the same output)
@pytest.mark.parametrize("argv, code", [
    (["run", SEA_HOP, "--plant", "sea-hop", "--steps", "40"], 0),
    (["plan", "draco", "--no-check", "--max-iterations", "1"], 1),
    (["plan", "draco", "--no-check", "--max-iterations", "1", "--backend", "cvxpy"], 1),
], ids=["run-sea-hop", "plan", "plan-cvxpy"])
def test_no_solver_banner_reaches_the_terminal(argv, code, capfd):
    done = subprocess.run([sys.executable, "-m", "specc", *argv], timeout=300)
    assert done.returncode == code
    out, err = capfd.readouterr()
    assert "HiGHS" not in out + err and "Copyright" not in out + err
    assert out.strip()  # the command printed its summary
