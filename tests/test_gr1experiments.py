"""The AMBA (synt15, jcss12) and GenBuf (genbuf) benchmark families of gr1experiments.

`tests/corpus/gr1experiments/` holds them in slugsin, unchanged; every instance is
realizable under Slugs' default reading (its README, with Slugs' times).  The small
instances run in the default test run (each well under 5 s), all the others in the slow
run (`pytest -m slow`), among them the 22 that needed more than two minutes each with
specc when the split was made (`synt15_128`, `synt15_160`, `genbuf_50` to `genbuf_100`,
`jcss12_10` to `jcss12_25`; as they do, and more, for Slugs: jcss12_5 takes Slugs 284 s;
`bench/gr1.py --large` times the largest as they are now).  `-k` leaves
instances out of a run.  `bench/corpus.py` prints specc's and Slugs' times side by side.
"""
from __future__ import annotations

import json
import re

import pytest

from specc.cli import main

from corpora import GR1EXPERIMENTS

GR1X = GR1EXPERIMENTS
SMALL = {"synt15_2", "synt15_4", "genbuf_3", "genbuf_5", "jcss12_2"}


def _instances():
    files = sorted(GR1X.glob("*/*.slugsin"),
                   key=lambda p: (p.parent.name, int(re.search(r"_(\d+)\.", p.name).group(1))))
    out = []
    for p in files:
        marks = [] if p.stem in SMALL else [pytest.mark.slow]
        out.append(pytest.param(p, id=p.stem, marks=marks))
    return out


def test_small_instances_are_in_the_default_run():
    names = {p.stem for p in GR1X.glob("*/*.slugsin")}
    assert SMALL <= names and {n.split("_")[0] for n in SMALL} == {"synt15", "jcss12", "genbuf"}


@pytest.mark.parametrize("path", _instances())
def test_gr1experiments_instance_is_realizable(path, capsys):
    code = main(["check", str(path), "--json"])
    cap = capsys.readouterr()
    out = json.loads(cap.out.strip().splitlines()[-1])
    assert code == 0 and out["realizable"], cap.err
    assert out["format"] == "slugsin" and out["vacuous"] is None


@pytest.mark.parametrize("name", sorted(SMALL))
def test_baseline_engine_agrees(name, capsys):
    """`--engine baseline` (the engine before the gr1x techniques, for bench/gr1.py)
    reaches the same verdict and summary on the small instances."""
    from specc.synth.gr1 import ENGINES
    from specc.cli import _build_parser
    action = next(a for a in _build_parser()._subparsers._group_actions[0].choices["check"]
                  ._actions if a.dest == "engine")
    assert tuple(action.choices) == tuple(ENGINES)
    path = next(GR1X.glob(f"*/{name}.slugsin"))
    outs = []
    for engine in ENGINES:
        code = main(["check", str(path), "--json", "--no-deadlock-check", "--engine", engine])
        outs.append((code, json.loads(capsys.readouterr().out.strip().splitlines()[-1])))
    (c1, o1), (c2, o2) = outs
    assert c1 == c2 == 0 and o1["realizable"] and o2["realizable"]
    # the rounds of Z differ (the default updates Z after each goal), and so do the
    # engine's own counts (`stats`: cpre calls, reorderings), not the answer
    same = lambda o: {k: v for k, v in o.items()  # noqa: E731
                      if k not in ("time_s", "timings_s", "z_rounds", "stats")}
    assert same(o1) == same(o2)
