"""The bundled examples: their verdicts, and the HSR work-delivery spec against the author's.

`examples/hsr_delivery.gr1` is the work-delivery spec of Schlossman (2019, ch. 3)
written idiomatically; `tests/data/hsr_delivery_slugs_literal.gr1` is a
line-by-line transcription of the author's `delivery.structuredslugs`.  What is
compared, strongest first:

1. *The same game.*  Both files are compiled into one BDD manager; the idiomatic
   variables are renamed onto the literal ones (`HSR_MAP`: same owner, same type
   and encoding, bit for bit) and then the initial conditions, the domains, the
   env and sys transition relations and the justice goals must be the *same
   BDDs*.  The transition relations are compared inside the domain of the
   current state (`rho & dom`): a transition system constrains only its declared
   states, so the two relations differ for codes that encode no value (r_state =
   5..7), which no play ever reaches (initial conditions and both safety
   conditions keep every state in the domain, and the solver intersects every
   fixpoint iterate with it).  Equal games have equal behaviours: the same
   allowed moves of each player from every state, hence the same winning region
   and the same strategies.  The initial backlog is left open (0..30) here, so
   this covers every BL_init at once.  A mutated copy must fail the comparison
   (so the check is not vacuous).
2. The winning regions, computed separately, are equal after renaming.
3. The verdicts for every initial backlog k in 0..30 are equal (and are the
   thesis' 9..26, plus the vacuous k = 0): fast, from the winning region with
   BL = k conjoined to the initial condition (the same BDD as compiling with
   `-D BL_INIT_LO=k -D BL_INIT_HI=k`, which is checked), and by compiling each
   k afresh (a subset by default, all k under `-m slow`).
4. When the author's own compiled `delivery.slugsin` (Slugs' StructuredSlugsParser
   output) is in tests/corpus/slugs, the literal transcription compiles
   to exactly the BDDs of its sections: the transcription, and specc's exact
   integer arithmetic, agree with Slugs on this file.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from specc.cli import main as cli_main
from specc.compiler import compile_text, make_backend
from specc.synth import DEFAULT_INIT, check_initial, solve

from conftest import EXAMPLES, ROOT, compile_example
from corpora import SLUGS

HSR = EXAMPLES / "hsr_delivery.gr1"
LITERAL = ROOT / "tests" / "data" / "hsr_delivery_slugs_literal.gr1"
SLUGSIN = SLUGS / "rschloss123-reactive_syntheis" / "hri_reactive_synthesis" / "delivery.slugsin"

# idiomatic name -> the author's name
HSR_MAP = {
    "human": "wait", "O[2]": "obstacle_2", "O[3]": "obstacle_3", "BL": "workload",
    "CW": "complete_work_at_workstation", "S": "complete_dropoff_success",
    "tries": "complete_dropoff_tries", "bl_same": "workload_stays_constant",
    "RS": "r_state", "refill": "workload_add", "heading[4]": "next_state_is_workstation",
    "HF": "complete_work_with_robot", "arriving": "next_arriving_at_0",
    "heading[2]": "next_is_2", "heading[3]": "next_is_3",
}
# the thesis' range, plus k = 0, where the environment has no legal first move
REALIZABLE_BACKLOGS = {0} | set(range(9, 27))
ALL_BACKLOGS = range(0, 31)
FAST_BACKLOGS = (0, 1, 8, 9, 26, 27, 30)


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _bl(k: int) -> dict[str, int]:
    return {"BL_INIT_LO": k, "BL_INIT_HI": k}


def _check(path: Path, *args: str) -> int:
    return cli_main(["check", str(path), *args])


def _compile(text: str, file: str = "<input>", **kw):
    """The game of an HSR spec, without the range check (a quarter of the time; the
    examples' checks run in `test_examples_compile_without_warnings`)."""
    return compile_text(text, file, check_ranges=False, **kw)


def _realizable(text: str, defines=None, **kw) -> bool:
    game = _compile(text, defines=defines or {})
    return solve(game, early_stop=True, **kw).realizable


# ---- the HSR verdicts ------------------------------------------------------------

@pytest.mark.parametrize("k, code", [(None, 0), (8, 1), (9, 0), (26, 0), (27, 1)])
def test_hsr_cli_verdicts(k, code, capsys):
    args = [] if k is None else ["-D", f"BL_INIT_LO={k}", "-D", f"BL_INIT_HI={k}"]
    assert _check(HSR, *args) == code
    out = capsys.readouterr().out
    assert ("verdict   REALIZABLE" if code == 0 else "verdict   UNREALIZABLE") in out


def test_hsr_cli_subprocess_json():
    r = subprocess.run([sys.executable, "-m", "specc", "check", str(HSR), "--json",
                        "-D", "BL_INIT_LO=27", "-D", "BL_INIT_HI=27"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    out = json.loads(r.stdout)
    assert out["realizable"] is False and out["init_semantics"] == "forall-exists"
    assert out["warnings"] == []  # the example compiles without warnings


@pytest.mark.parametrize("k, expected", [(8, False), (9, True), (26, True), (27, False)])
def test_hsr_library_verdicts(k, expected):
    assert _realizable(_text(HSR), _bl(k)) is expected


def test_literal_cli_default_is_realizable(capsys):
    assert _check(LITERAL) == 0


def test_hsr_initial_semantics_as_slugs():
    # Slugs on the author's file: realizable by default, unrealizable with
    # --sysInitRoboticsSemantics (tests/corpus/slugs/verdicts.tsv)
    for path in (HSR, LITERAL):
        assert _realizable(_text(path)) is True
        assert _realizable(_text(path), init="robotics") is False


# ---- the same game --------------------------------------------------------------

class _Pair:
    """Both HSR specs compiled into one BDD manager, with all initial backlogs allowed."""

    def __init__(self, idiomatic_text: str, defines=None):
        d = {"BL_INIT_LO": 0, "BL_INIT_HI": 30, **(defines or {})}
        self.bdd = make_backend("cudd")
        self.gi = _compile(idiomatic_text, "hsr_delivery.gr1", defines=d, backend=self.bdd)
        self.gl = _compile(_text(LITERAL), "literal.gr1",
                           defines={"BL_INIT_LO": 0, "BL_INIT_HI": 30}, backend=self.bdd)
        self.renaming = {}
        for v in self.gi.variables:
            w = self.gl.var(HSR_MAP[v.name])
            assert (v.owner, v.nbits, v.size) == (w.owner, w.nbits, w.size), (v, w)
            self.renaming.update(zip(v.bits + v.next_bits, w.bits + w.next_bits))

    def r(self, u):
        return self.bdd.rename(u, self.renaming)

    def differences(self) -> list[str]:
        gi, gl, r = self.gi, self.gl, self.r
        dom = gl.dom
        checks = {
            "domain": r(gi.dom) == dom,
            "env init": r(gi.env_init) == gl.env_init,
            "sys init": r(gi.sys_init) == gl.sys_init,
            "env safety": r(gi.rho_env) & dom == gl.rho_env & dom,
            "sys safety": r(gi.rho_sys) & dom == gl.rho_sys & dom,
            "env justice": [r(u) for _n, u in gi.env_justice] == [u for _n, u in gl.env_justice],
            "sys justice": [r(u) for _n, u in gi.sys_justice] == [u for _n, u in gl.sys_justice],
        }
        return [k for k, ok in checks.items() if not ok]


@pytest.fixture(scope="module")
def pair():
    p = _Pair(_text(HSR))
    p.si, p.sl = solve(p.gi), solve(p.gl)
    return p


def test_variable_map_is_a_bijection(pair):
    assert sorted(v.name for v in pair.gi.variables) == sorted(HSR_MAP)
    assert sorted(v.name for v in pair.gl.variables) == sorted(HSR_MAP.values())


def test_same_game(pair):
    assert pair.differences() == []


def test_same_winning_region(pair):
    assert pair.si.complete and pair.sl.complete
    assert pair.r(pair.si.winning) == pair.sl.winning


def _sweep(game, winning) -> dict[int, bool]:
    """Verdict for each single initial backlog, from one winning region."""
    out = {}
    bl = game.var("BL" if "BL" in {v.name for v in game.variables} else "workload")
    for k in range(bl.lo, bl.hi + 1):
        g = _Restricted(game, game.env_init & game.encode({bl.name: k}))
        out[k] = check_initial(g, winning, DEFAULT_INIT)[0]
    return out


class _Restricted:
    """`game` with another env initial condition (what check_initial reads)."""

    def __init__(self, game, env_init):
        self._g, self.env_init = game, env_init

    def __getattr__(self, name):
        return getattr(self._g, name)


def test_verdicts_for_every_initial_backlog(pair):
    idiomatic = _sweep(pair.gi, pair.si.winning)
    literal = _sweep(pair.gl, pair.sl.winning)
    assert idiomatic == literal
    assert {k for k, ok in literal.items() if ok} == REALIZABLE_BACKLOGS


@pytest.mark.parametrize("k", [0, 9, 27])
def test_single_backlog_compile_is_a_slice(pair, k):
    # compiling with -D BL_INIT_LO=k -D BL_INIT_HI=k gives the open-range env init
    # with BL = k conjoined: the sweep above is about the same games as the CLI's
    for path, game, name in ((HSR, pair.gi, "BL"), (LITERAL, pair.gl, "workload")):
        g = _compile(_text(path), defines=_bl(k), backend=pair.bdd)
        assert g.env_init == game.env_init & game.encode({name: k})


@pytest.mark.parametrize("k", FAST_BACKLOGS)
def test_fresh_compile_verdicts_agree(k):
    got = {_realizable(_text(p), _bl(k)) for p in (HSR, LITERAL)}
    assert got == {k in REALIZABLE_BACKLOGS}


@pytest.mark.slow
@pytest.mark.parametrize("k", ALL_BACKLOGS)
def test_fresh_compile_verdicts_agree_all(k):
    assert _check(HSR, "-D", f"BL_INIT_LO={k}", "-D", f"BL_INIT_HI={k}") == \
        _check(LITERAL, "-D", f"BL_INIT_LO={k}", "-D", f"BL_INIT_HI={k}") == \
        (0 if k in REALIZABLE_BACKLOGS else 1)


@pytest.mark.parametrize("old, new, part", [
    ("const V1_MAX = 2 ", "const V1_MAX = 3 ", "env safety"),
    ("const BL_SAFE = 26 ", "const BL_SAFE = 25 ", "sys safety"),
    ("const RS_INIT = 1 ", "const RS_INIT = 0 ", "sys init"),
    ("assume init !CW\n", "", "env init"),
    ("  edge 2 -> 1 when !HF\n", "  edge 2 -> 1\n", "sys safety"),
    ("guarantee visit_workstation: always eventually RS = N\n", "", "sys justice"),
])
def test_the_game_comparison_sees_a_change(old, new, part):
    text = _text(HSR)
    assert old in text
    assert part in _Pair(text.replace(old, new)).differences()


# ---- initial backlog 0 ---------------------------------------------------------------

def test_backlog_zero_is_vacuous():
    for path in (HSR, LITERAL):
        g = _compile(_text(path), defines=_bl(0))
        b = g.bdd
        start = g.env_init & g.sys_init
        assert start != b.false
        # no initial state has a move allowed by the environment's safety condition
        assert start & b.exist(g.xp, g.rho_env) == b.false
        assert solve(g).realizable


def test_backlog_zero_culprit_in_the_authors_file():
    # `workload = 0 & r_state != 4 -> wait` (ENV_TRANS, line 56) against ENV_INIT
    # `!wait` (line 25) and SYS_INIT `r_state = 1`: without either, BL = 0 loses
    text = _text(LITERAL)
    for line in ("assume et56:", "assume ei25:"):
        cut = "\n".join(x for x in text.splitlines() if not x.startswith(line))
        assert cut != text
        assert _realizable(cut, _bl(0)) is False


def test_backlog_zero_thesis_reading():
    # the variant suggested in the example's comment: the human may start waiting
    text = _text(HSR)
    assert "  init work\n" in text
    g = _compile(text.replace("  init work\n", "  init work, wait\n"),
                 defines={"BL_INIT_LO": 0, "BL_INIT_HI": 30})
    verdicts = _sweep(g, solve(g).winning)
    assert {k for k, ok in verdicts.items() if ok} == set(range(9, 27))


# ---- the literal transcription against the author's compiled slugsin ------------------

def _slugsin_sections(path: Path) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    cur = None
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            cur = line
            out.setdefault(cur, [])
        else:
            out[cur].append(line)
    return out


def _slugsin_formula(line: str, bdd):
    """A slugsin line (Polish notation with `$ n` memories and `? i` references) as a BDD
    over specc's bit names (`workload@0.0.30` is bit 0 of workload, `wait` is `wait@0`)."""
    toks = line.split()
    pos = 0
    mems: list[list] = []

    def bit(tok: str):
        primed = tok.endswith("'")
        name = tok.rstrip("'")
        if "@" in name:
            base, rest = name.split("@", 1)
            name = f"{base}@{rest.split('.')[0]}"
        else:
            name += "@0"
        return bdd.var(name + ("'" if primed else ""))

    def parse():
        nonlocal pos
        t = toks[pos]
        pos += 1
        if t in ("|", "&", "^"):
            a, b = parse(), parse()
            return a | b if t == "|" else (a & b if t == "&" else bdd.xor(a, b))
        if t == "!":
            return ~parse()
        if t in ("0", "1"):
            return bdd.true if t == "1" else bdd.false
        if t == "$":
            n = int(toks[pos])
            pos += 1
            mems.append([])
            for _ in range(n):
                mems[-1].append(parse())
            return mems.pop()[-1]
        if t == "?":
            i = int(toks[pos])
            pos += 1
            return mems[-1][i]
        return bit(t)

    u = parse()
    assert pos == len(toks), line
    return u


def test_literal_is_the_authors_compiled_slugsin():
    g = _compile(_text(LITERAL))  # BL_init 9..26, as in the file
    b = g.bdd
    sec = _slugsin_sections(SLUGSIN)

    def conj(name):
        u = b.true
        for line in sec.get(name, []):
            u &= _slugsin_formula(line, b)
        return u

    # the slugsin's sections include Slugs' range constraints, which specc adds itself
    assert conj("[ENV_INIT]") == g.env_init
    assert conj("[SYS_INIT]") == g.sys_init
    assert conj("[ENV_TRANS]") == g.rho_env
    assert conj("[SYS_TRANS]") == g.rho_sys
    assert [_slugsin_formula(x, b) for x in sec["[SYS_LIVENESS]"]] == \
        [u for _n, u in g.sys_justice]
    assert not sec.get("[ENV_LIVENESS]") and [n for n, _u in g.env_justice] == ["true"]


# ---- the HSR family ----------------------------------------------------------------

@pytest.mark.parametrize("defines, code", [
    ({"N": 3}, 0),                                          # the thesis' N = 3
    ({"N": 3, "BL_INIT_LO": 4, "BL_INIT_HI": 4}, 1),
    ({"N": 3, "BL_INIT_LO": 5, "BL_INIT_HI": 5}, 0),
    ({"N": 6}, 1),                                          # longer trips need more backlog
    ({"N": 6, "BL_INIT_LO": 17}, 0),
    ({"N": 6, "BL_INIT_LO": 16, "BL_INIT_HI": 16}, 1),
    # backlog at twice the resolution (1 unit = 1.67 %)
    ({"BL_MAX": 60, "DELTA": 30, "BL_SAFE": 52, "V1_MAX": 4, "V2_MAX": 10,
      "BL_INIT_LO": 17, "BL_INIT_HI": 52}, 0),
    ({"BL_MAX": 60, "DELTA": 30, "BL_SAFE": 52, "V1_MAX": 4, "V2_MAX": 10,
      "BL_INIT_LO": 16, "BL_INIT_HI": 16}, 1),
])
def test_hsr_family(defines, code):
    args = [a for k, v in defines.items() for a in ("-D", f"{k}={v}")]
    assert _check(HSR, *args) == code


# ---- the other examples -------------------------------------------------------------

@pytest.mark.parametrize("name, defines, code", [
    ("arbiter", {}, 0),
    ("arbiter", {"N": 1}, 0),
    ("arbiter", {"N": 5}, 0),
    ("arbiter", {"IMMEDIATE": 1}, 1),
    ("arbiter", {"IMMEDIATE": 1, "N": 1}, 0),
    ("grid_robot", {}, 0),
    ("grid_robot", {"FAIR_DOOR": 0}, 1),
    ("grid_robot", {"COLS": 8, "ROWS": 5, "WALL": 4}, 0),
    ("until", {}, 0),
    ("until", {"ASSUME_GO": 0}, 1),
    ("until", {"CALM": 0}, 1),
])
def test_example_verdicts(name, defines, code):
    args = [a for k, v in defines.items() for a in ("-D", f"{k}={v}")]
    assert _check(EXAMPLES / f"{name}.gr1", *args) == code


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.gr1")), ids=lambda p: p.name)
def test_examples_compile_without_warnings(path):
    game = compile_example(path.name)
    assert [w.message for w in game.warnings] == []
