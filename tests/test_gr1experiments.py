"""The AMBA (synt15, jcss12) and GenBuf (genbuf) benchmark families of gr1experiments.

`tests/corpus/gr1experiments/` holds them in slugsin, unchanged; every instance is
realizable under Slugs' default reading (its README, with Slugs' times).  The small
instances run in the default test run (each well under 5 s), all the others in the slow
run (`pytest -m slow`), except the 22 that need more than two minutes each (as they do,
and more, for Slugs: jcss12_5 takes Slugs 284 s and specc 26 s); those run only with
`SPECC_GR1X_ALL=1` set.  `bench/corpus.py` prints specc's and Slugs' times side by side.
"""
from __future__ import annotations

import json
import os
import pathlib
import re

import pytest

from specc.cli import main

from corpora import GR1EXPERIMENTS

ROOT = pathlib.Path(__file__).resolve().parent.parent
GR1X = GR1EXPERIMENTS
SMALL = {"synt15_2", "synt15_4", "genbuf_3", "genbuf_5", "jcss12_2"}
# more than 120 s each with specc (bench/corpus.py, 2 cores)
HUGE = {"synt15_128", "synt15_160", "genbuf_50", "genbuf_65", "genbuf_80", "genbuf_100"} | {
    f"jcss12_{n}" for n in range(10, 26)}
_ALL = os.environ.get("SPECC_GR1X_ALL") == "1"


def _instances():
    files = sorted(GR1X.glob("*/*.slugsin"),
                   key=lambda p: (p.parent.name, int(re.search(r"_(\d+)\.", p.name).group(1))))
    out = []
    for p in files:
        marks = [] if p.stem in SMALL else [pytest.mark.slow]
        if p.stem in HUGE and not _ALL:
            marks.append(pytest.mark.skip(reason="over two minutes; set SPECC_GR1X_ALL=1"))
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
