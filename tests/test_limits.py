"""`--timeout` and `--memory-limit` of check and synth (specc/limits.py): exit 4 with
what was reached (phase, Z round, BDD sizes), never a hang, an OOM kill or a traceback;
and a check that ends in time is unchanged.  The slow instance is jcss12_5 (~20 s
whole), stopped after 1 s; memory is exhausted by a spec whose BDD is exponential in
its declared order, with CUDD's reordering turned off in the child process."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from specc import limits
from specc.cli import EXIT_LIMIT, main
from specc.lang import SpeccUsageError

from conftest import EXAMPLES, ROOT

JCSS5 = str(ROOT / "tests" / "corpus" / "gr1experiments" / "jcss12" / "jcss12_5.slugsin")
ARBITER = str(EXAMPLES / "arbiter.gr1")
posix = pytest.mark.skipif(not hasattr(os, "fork"), reason="POSIX limits")


def _specc(*args: str, code: str | None = None, timeout: float = 60):
    """specc as the program (a child process), or `code` before main() in that child."""
    prog = ["-m", "specc"] if code is None else ["-c", code + _MAIN]
    t = time.perf_counter()
    done = subprocess.run([sys.executable, *prog, *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)
    return done, time.perf_counter() - t


_MAIN = "\nimport sys\nfrom specc.cli import main\nsys.argv[0] = 'specc'\nraise SystemExit(main())\n"


def test_the_cli_and_the_limits_agree_on_the_exit_status():
    assert EXIT_LIMIT == limits.EXIT_LIMIT == 4
    code = "import sys, specc.cli; print('specc.limits' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "False"  # imported only when a limit is given


def test_sizes_and_seconds_are_parsed_or_refused():
    assert limits.parse_size("512M") == 512 * 2**20
    assert limits.parse_size("4G") == limits.parse_size("4GiB") == 4 * 2**30
    assert limits.parse_size("1.5g") == 3 * 2**29
    for bad in ("lots", "12X", "-1G"):
        with pytest.raises(SpeccUsageError, match="expected a size such as 512M"):
            limits.parse_size(bad)
    with pytest.raises(SpeccUsageError, match="at least 128 MiB"):
        limits.parse_size("512")  # bytes: surely a missing unit
    assert limits.parse_seconds("2.5") == 2.5
    for bad in ("0", "-1", "nan", "inf", "soon"):
        with pytest.raises(SpeccUsageError, match="positive number of seconds"):
            limits.parse_seconds(bad)


@posix
def test_a_check_within_its_limits_prints_what_it_prints_without(capsys):
    assert main(["check", ARBITER]) == 0
    plain = capsys.readouterr()
    assert main(["check", ARBITER, "--timeout", "60", "--memory-limit", "2G"]) == 0
    limited = capsys.readouterr()
    strip = lambda text: [line for line in text.splitlines() if not line.startswith("time")]  # noqa: E731
    assert strip(limited.out) == strip(plain.out) and limited.err == plain.err
    import resource
    assert resource.getrlimit(resource.RLIMIT_AS)[0] == resource.RLIM_INFINITY  # restored


@posix
def test_timeout_in_process_names_the_phase_and_z_round(capsys):
    t = time.perf_counter()
    code = main(["check", JCSS5, "--timeout", "1"])
    assert time.perf_counter() - t < 10
    out, err = capsys.readouterr()
    assert code == EXIT_LIMIT == 4 and out == ""  # no half report
    head, note = err.splitlines()[:2]
    assert head == ("error[E068]: out of time (--timeout 1 s) in the fixpoint: raise the "
                    "limit or try smaller -D values")
    assert "Traceback" not in err
    assert "reached: Z round 1, system goal " in note and " live BDD nodes (peak " in note


@posix
def test_timeout_as_the_program_json(tmp_path):
    done, took = _specc("check", JCSS5, "--timeout", "2", "--json")
    assert done.returncode == 4 and took < 2 + limits.GRACE + 5
    error = json.loads(done.stdout)["error"]
    state = error["limit"]
    assert error["code"] == "E068" and state["limit"] == "timeout"
    assert state["phase"] == "fixpoint" and state["z_round"] >= 1 and state["goals"] == 7
    assert state["bdd_nodes"] > 0 and state["peak_bdd_nodes"] >= state["bdd_nodes"]
    assert 2 <= state["elapsed_s"] < 4 and state["peak_rss_bytes"] > 0


@posix
def test_synth_stops_at_its_timeout_too():
    done, _took = _specc("synth", JCSS5, "--emit", "json", "--timeout", "3")
    assert done.returncode == 4 and done.stdout == ""  # nothing written to stdout
    assert done.stderr.startswith("error[E068]: out of time (--timeout 3 s) in the ")


_STUCK = """
import specc.limits as L
L.GRACE = 0.5
L._Sampler._raise = L._Sampler.__call__
def stuck(self, signum, frame):  # samples, but never raises: a BDD call that never returns
    self.deadline = None
    return L._Sampler._raise(self, signum, frame)
L._Sampler.__call__ = stuck
"""


@posix
def test_a_stuck_operation_is_ended_by_the_supervising_parent():
    done, took = _specc("check", JCSS5, "--timeout", "1", code=_STUCK)
    assert done.returncode == 4 and took < 8 and done.stdout == ""
    assert "out of time (--timeout 1 s) in the fixpoint" in done.stderr
    assert "the work was ended" in done.stderr and "Z round 1" in done.stderr


_NO_REORDERING = """
import specc.compiler.bdd as bdd
_init = bdd.CuddBackend.__init__
def init(self):
    _init(self)
    self.bdd.configure(reordering=False)  # x0..x39 before y0..y39, kept: 2^40 nodes
bdd.CuddBackend.__init__ = init
"""


def _equalities(tmp_path, n=40):
    spec = tmp_path / "eq.gr1"
    spec.write_text("\n".join([f"env x{i} : bool" for i in range(n)]
                              + [f"sys y{i} : bool" for i in range(n)]
                              + ["guarantee always " + " & ".join(f"(x{i} <-> y{i})"
                                                                 for i in range(n))]) + "\n")
    return str(spec)


@posix
def test_memory_limit_ends_cleanly_with_the_bdd_sizes(tmp_path):
    done, took = _specc("check", _equalities(tmp_path), "--memory-limit", "150M", "--json",
                        code=_NO_REORDERING)
    assert done.returncode == 4, done.stderr
    error = json.loads(done.stdout)["error"]
    assert error["limit"]["limit"] == "memory" and error["limit"]["phase"] == "compilation"
    assert error["limit"]["bdd_nodes"] > 100_000
    assert error["message"].startswith("out of memory (--memory-limit 150 MiB)")
    assert "Traceback" not in done.stderr and "bug in specc" not in done.stderr
    # the same spec with CUDD's reordering, as specc runs it, is easy
    ok, _took = _specc("check", _equalities(tmp_path), "--memory-limit", "150M")
    assert ok.returncode == 0 and "REALIZABLE" in ok.stdout


@pytest.mark.slow
def test_memory_limit_in_code_generation_is_a_limit_not_a_verdict():
    """The code generator's own manager is sized for the limit too (compiler.bdd,
    cudd_manager): unsized, CUDD's failed allocation ended the process with status 1,
    the exit status of an unrealizable spec.  synt15_14's emission needs about 1 GiB,
    the rest a tenth of it (about 30 s)."""
    spec = ROOT / "tests" / "corpus" / "gr1experiments" / "synt15" / "synt15_14.slugsin"
    done, _took = _specc("synth", str(spec), "--emit", "python", "--form", "symbolic",
                         "-o", os.devnull, "--memory-limit", "700M", timeout=300)
    assert done.returncode == 4, done.stderr[-2000:]
    assert "out of memory (--memory-limit 700 MiB) in the code generation" in done.stderr


def test_limits_are_refused_when_malformed(capsys):
    assert main(["check", ARBITER, "--timeout", "0"]) == 2
    assert "--timeout 0: expected a positive number of seconds" in capsys.readouterr().err
    assert main(["synth", ARBITER, "--emit", "json", "--memory-limit", "x"]) == 2
    assert "--memory-limit 'x': expected a size" in capsys.readouterr().err


def test_every_headline_is_under_120_characters():
    for _module, _function, phase in limits._STAGES:
        for lim in (limits.Limits(timeout=86400.5), limits.Limits(memory=1023 * 2**30)):
            e = limits.LimitReached("timeout" if lim.timeout else "memory", lim, {"phase": phase})
            assert len(e.render().splitlines()[0]) < 120


def test_the_stage_of_a_frame_names_the_phase():
    # the phase is read from the stack by module name: the stages must keep these names
    import importlib
    for module, _function, _phase in limits._STAGES:
        importlib.import_module(module)
