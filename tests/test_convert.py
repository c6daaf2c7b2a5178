"""`specc convert`: the `.gr1` printer, Slugs files to readable `.gr1`, and specs to Slugs'
formats, checked by meaning (BDDs, verdicts), on the corpus and on random specs.

The issue's "done when": `structuredslugs -> gr1 -> slugsin` (and `slugsin -> gr1 ->
slugsin`) keeps Slugs' verdict on every corpus file under both initial-condition
readings, and every `.gr1` example exported to slugsin has the verdict of the example.
"""
from __future__ import annotations

import csv
import json
import pathlib
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import specgen
from specc.cli import main
from specc.compiler import classify, compile_spec, elaborate
from specc.compiler.bdd import make_backend
from specc.compiler.export_slugs import slugs_names, to_slugsin, to_structuredslugs
from specc.lang import SpeccError, parse
from specc.lang import ast as A
from specc.lang.printer import format_expr, format_spec
from specc.lang.formats import SpeccUnsupportedError, format_for, parse_as
from specc.lang.slugs.to_gr1 import readable, to_gr1
from specc.lang.slugs.slugsin import read_slugsin
from specc.synth import solve

from corpora import SLUGS

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = SLUGS
EXAMPLES = sorted((ROOT / "examples").glob("*.gr1")) + sorted((ROOT / "tests" / "data").glob("*.gr1"))
SLOW_EXAMPLES = {"hsr_delivery.gr1", "hsr_delivery_slugs_literal.gr1"}


def _gr1(spec_ast, defines=None):
    return classify(elaborate(spec_ast, defines))


def _verdicts(spec_ast) -> tuple[bool, bool]:
    """(forall-exists, forall-forall) realizability, from one compiled game."""
    game = compile_spec(spec_ast, check_ranges=False)
    return tuple(solve(game, init=i, early_stop=True).realizable
                 for i in ("forall-exists", "forall-forall"))


_EXPORT = {"slugsin": to_slugsin, "structuredslugs": to_structuredslugs}


def _through(fmt: str, spec_ast, file: str) -> tuple[bool, bool]:
    """`_verdicts` of the spec exported to Slugs' format `fmt` and read back as `file`."""
    return _verdicts(parse_as(fmt, _EXPORT[fmt](_gr1(spec_ast)), file))


def _parts(g) -> list:
    return [g.env_init, g.sys_init, g.rho_env, g.rho_sys,
            *[u for _n, u in g.env_justice], *[u for _n, u in g.sys_justice]]


def _same_game_through_slugsin(spec_ast) -> None:
    """The spec and its slugsin export have the same game, BDD for BDD (bits renamed)."""
    gr1 = _gr1(spec_ast)
    back = read_slugsin(to_slugsin(gr1), "exported.slugsin")
    bdd = make_backend("cudd")
    g1, g2 = compile_spec(spec_ast, backend=bdd), compile_spec(back.spec, backend=bdd)
    rename = {}
    for v in g1.variables:
        for bit, name in zip(v.bits, slugs_names(v)):
            b = back.names[name]
            rename[f"{b}@0"], rename[f"{b}@0'"] = bit, bit + "'"
    care = g1.dom & g1.prime(g1.dom)
    assert [bdd.rename(u, rename) & care for u in _parts(g2)] == [u & care for u in _parts(g1)]


# ---- the printer ----------------------------------------------------------------------

def _doc_blocks() -> list[str]:
    text = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    return re.findall(r"```gr1\n(.*?)```", text, re.S)


@pytest.mark.parametrize("source", [p.read_text(encoding="utf-8") for p in EXAMPLES]
                         + _doc_blocks(), ids=[p.name for p in EXAMPLES]
                         + [f"language.md#{i}" for i in range(len(_doc_blocks()))])
def test_printer_round_trips_examples_and_documented_snippets(source):
    spec = parse(source, "a.gr1")
    assert parse(format_spec(spec), "b.gr1").items == spec.items


@settings(max_examples=40, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(specgen.specs(depth=3))
def test_printer_round_trips_random_specs(text):
    spec = parse(text, "a.gr1")
    assert parse(format_spec(spec), "b.gr1").items == spec.items


@pytest.mark.parametrize("text, printed", [
    ("a -> b -> c", "a -> b -> c"),
    ("(a -> b) -> c", "(a -> b) -> c"),
    ("a | b & c", "a | b & c"),
    ("(a | b) & c", "(a | b) & c"),
    ("!(a & b)", "!(a & b)"),
    ("!x = 1", "!x = 1"),
    ("x - (y - 1) = 2 * (x + 1)", "x - (y - 1) = 2 * (x + 1)"),
    ("next(x + 1) = y'", "next(x + 1) = y'"),
    ("a xor b | c", "a xor b | c"),
    ("a | (b xor c)", "a | (b xor c)"),
    ("(forall i in 1..2: p[i]) & q", "(forall i in 1..2: p[i]) & q"),
    ("G (a -> F b)", "G (a -> F b)"),
    ("a U b U c", "a U b U c"),
    ("(a U b) U c", "(a U b) U c"),
    ("x in {1, 2} & y in 0..N - 1", "x in {1, 2} & y in 0..N - 1"),
])
def test_printer_uses_the_fewest_parentheses(text, printed):
    e = parse(f"guarantee {text}").items[0].body
    assert format_expr(e) == printed


def test_printer_is_iterative_on_deep_formulas():
    e = A.Name("v0")
    for i in range(1, 5000):
        e = A.Binary("->", A.Name(f"v{i}"), e)  # right-nested: no parentheses needed
    assert format_expr(e).count("->") == 4999


def test_printer_notes_header_and_footer():
    spec = parse("sys a : bool\nguarantee always a\n")
    out = format_spec(spec, notes={1: ["section", "# kept"]}, header=["top"], footer=["end"])
    assert out == "# top\nsys a : bool\n\n# section\n# kept\nguarantee always a\n\n# end\n"


# ---- Slugs files to readable .gr1 -----------------------------------------------------

_BITS = """[INPUT]
x@0.0.5
x@1
x@2
a
[OUTPUT]
y@0.0.3
y@1
[ENV_INIT]
# x starts at 0
& ! x@0.0.5 & ! x@1 ! x@2
## Variable limits: 0<=x<=5
| ! x@2 ! x@1
[ENV_TRANS]
| ! x@2' ! x@1'
[SYS_TRANS]
$ 4 x@0.0.5 & x@1 ? 0 ^ x@2 ? 1 & & ! ^ y@0.0.3' ! ? 0 ! ^ y@1' ^ x@1 ? 0 & ! ? 2 ! & x@2 ? 1
| ! a' & y@1' y@0.0.3'
^ x@0.0.5 a
[SYS_LIVENESS]
& ! y@0.0.3 ! y@1
"""


def test_slugsin_integers_are_recovered():
    r = readable("slugsin", _BITS, "bits.slugsin")
    text = format_spec(r.spec, notes=r.notes, footer=r.footer)
    assert r.integers == {"x": (0, 5, ("x_0_0_5", "x_1", "x_2")), "y": (0, 3, ("y_0_0_3", "y_1"))}
    assert "env x : 0..5" in text and "sys y : 0..3" in text and "env a : bool" in text
    assert "assume init x = 0" in text  # a cube of all the bits
    assert "guarantee always a' -> y' = 3" in text
    assert "y' = x + 1" in text  # the adder, recovered as a sum
    assert "guarantee always eventually y = 0" in text
    # a bit read on its own is a define; the range lines are implied by the type
    assert "define x_bit0 := x in {1, 3, 5}" in text and "x_bit0 xor a" in text
    assert text.count("range constraint of `x : 0..5`") == 2
    # comments come along, before the section heading they preceded or after it
    assert "# x starts at 0" in text and "# ---- [ENV_INIT]" in text
    # and the meaning is the slugsin's, on the values the types allow
    same_on_values(_BITS, r)


def same_on_values(slugsin_text: str, r) -> None:
    imp = read_slugsin(slugsin_text, "bits.slugsin")
    spec = parse(format_spec(r.spec, notes=r.notes, footer=r.footer), "converted.gr1")
    bdd = make_backend("cudd")
    g1, g2 = compile_spec(imp.spec, backend=bdd), compile_spec(spec, backend=bdd)
    rename = {}
    for name, (_lo, _hi, bits) in r.integers.items():
        for i, b in enumerate(bits):
            rename[f"{b}@0"], rename[f"{b}@0'"] = f"{name}@{i}", f"{name}@{i}'"
    care = g2.dom & g2.prime(g2.dom)
    assert [bdd.rename(u, rename) & care for u in _parts(g1)] == [u & care for u in _parts(g2)]


def test_slugsin_bits_without_their_range_constraint_stay_booleans():
    text = _BITS.replace("| ! x@2 ! x@1\n", "")
    r = readable("slugsin", text, "bits.slugsin")
    assert set(r.integers) == {"y"}  # 0..3 needs no range constraint
    printed = format_spec(r.spec)
    assert "env x_0_0_5 : bool" in printed and "env x_2 : bool" in printed
    same_on_values(text, r)


def test_structuredslugs_to_gr1_keeps_the_source_readable():
    src = ("[INPUT]\n# the request\nreq\nx:0...3\n[OUTPUT]\ng\n[ENV_TRANS]\nx' = x + 1 -> req'\n"
           "[SYS_TRANS]\n# answer\nreq -> g'\n[SYS_LIVENESS]\ng\n# trailing\n")
    out = to_gr1("structuredslugs", src, "t.structuredslugs", header=["made here"])
    assert out.splitlines()[0] == "# made here"
    for line in ("# ---- [INPUT]: inputs (env variables) ----", "# the request", "env req : bool",
                 "env x : 0..3", "assume always x' = x + 1 -> req'", "# answer",
                 "guarantee always req -> g'", "guarantee always eventually g", "# trailing"):
        assert line in out.splitlines(), line
    assert _verdicts(parse(out)) == _verdicts(parse_as("structuredslugs", src))


def test_deep_slugsin_lines_are_cut_into_defines():
    n = 120  # `! & a ! & a ...` alternates operators: no chain to balance; 240 levels
    line = "! & a " * n + "a"
    text = f"[OUTPUT]\na\n[SYS_INIT]\n{line}\n"
    out = to_gr1("slugsin", text, "deep.slugsin")
    assert "define part" in out
    spec = parse(out, "deep.gr1")  # within the parser's nesting limit
    bdd = make_backend("cudd")
    g1 = compile_spec(parse_as("slugsin", text, "deep.slugsin"), backend=bdd)
    assert compile_spec(spec, backend=bdd).sys_init == g1.sys_init


# ---- specs to Slugs' formats ----------------------------------------------------------

_ARITH = """
env x : 0..5
env c : {red, green, blue}
sys y : -2..9
sys t : 3..3
sys ok : bool
assume init x = 0
assume always x' = x + 1 | x' = 0
guarantee init y = -2
guarantee always y' = x + y - 1 | 3 * y' <= 2 * x - 4
guarantee always c = green -> ok'
guarantee always eventually ok & t = 3
guarantee always (ok -> eventually y = 9)
"""


def test_slugsin_export_uses_slugs_names_buffers_and_range_lines():
    out = to_slugsin(_gr1(parse(_ARITH, "arith.gr1")))
    lines = out.splitlines()
    assert lines[0].startswith("# .slugsin written by specc ") and "sha256" in lines[0]
    for name in ("x@0.0.5", "x@1", "x@2", "c@0.0.2", "c@1", "y@0.-2.9", "y@3", "ok", "__resp1"):
        assert name in lines, name
    assert "t@0.3.3" not in out  # one value: no bit
    assert "# range: 0 <= x' <= 5" in lines and "# range: -2 <= y <= 9" in lines
    assert any(line.startswith("$ ") and "? " in line for line in lines)  # the adders share
    back = read_slugsin(out, "arith.slugsin")  # Slugs' reading rules hold (checked on import)
    assert back.names["y@0.-2.9"]
    _same_game_through_slugsin(parse(_ARITH, "arith.gr1"))


def test_structuredslugs_export_moves_terms_and_shifts_negative_ranges():
    out = to_structuredslugs(_gr1(parse(_ARITH, "arith.gr1")))
    assert "y:0...11" in out and "stored as y - (-2)" in out
    assert "c:0...2" in out and "values 0 = red, 1 = green, 2 = blue" in out
    assert "y' + 1 = x + y" in out  # y' = x + y - 1, y stored as y + 2
    assert "y' + y' + y' <= x + x + 2" in out  # 3 y' <= 2 x - 4: naturals only
    back = parse_as("structuredslugs", out, "arith.structuredslugs")
    assert _verdicts(back) == _verdicts(parse(_ARITH))


def test_structuredslugs_export_refuses_what_it_cannot_write():
    spec = parse("env x : 0..1\nsys y : 0..200\nguarantee always y' = 100 * x\n")
    with pytest.raises(SpeccUnsupportedError, match="factor 100"):
        to_structuredslugs(_gr1(spec))
    assert "slugsin" in str(pytest.raises(SpeccError, to_structuredslugs, _gr1(spec)).value)


@settings(max_examples=25, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(specgen.specs(wide=True), st.sampled_from(["slugsin", "structuredslugs"]))
def test_random_specs_keep_their_game_through_slugs_formats(text, fmt):
    spec = parse(text, "r.gr1")
    if fmt == "slugsin":
        _same_game_through_slugsin(spec)
    else:
        assert _through(fmt, spec, "r.structuredslugs") == _verdicts(spec)


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow)
                                  if p.name in SLOW_EXAMPLES else p for p in EXAMPLES],
                         ids=[p.name for p in EXAMPLES])
def test_examples_keep_their_verdicts_through_slugsin(path):
    spec = parse(path.read_text(encoding="utf-8"), str(path))
    assert _through("slugsin", spec, "x.slugsin") == _verdicts(spec)


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_examples_keep_their_verdicts_through_structuredslugs(path):
    spec = parse(path.read_text(encoding="utf-8"), str(path))
    assert _through("structuredslugs", spec, "x.ss") == _verdicts(spec)


def test_hsr_example_keeps_its_game_through_slugsin():
    # the slow verdict test above, as a (fast) BDD comparison of the game's parts
    _same_game_through_slugsin(parse((ROOT / "examples" / "hsr_delivery.gr1").read_text(),
                                     "hsr_delivery.gr1"))


# ---- the corpus: round trips keep Slugs' verdicts ----------------------------------------

def _rows():
    path = CORPUS / "verdicts.tsv"
    if not path.exists():
        return []
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return [r for r in rows if r["slugs_verdict"] in ("realizable", "unrealizable")]


def _fmt(path: str) -> str:
    return "slugsin" if path.endswith(".txt") else format_for(path)


_PLAIN = _rows()


def _round_trip(row: dict, fmt: str) -> tuple[tuple[bool, bool], tuple[bool, bool]]:
    """(specc's verdicts on the corpus file of `row` converted to `.gr1`, then to `fmt`,
    Slugs' verdicts on the file)."""
    text = (CORPUS / row["path"]).read_text(encoding="utf-8")
    gr1_text = to_gr1(_fmt(row["path"]), text, row["path"])
    got = _through(fmt, parse(gr1_text, "converted.gr1"), f"round-trip.{fmt}")
    want = tuple(row[c] == "realizable" for c in ("slugs_verdict", "slugs_robotics_verdict"))
    return got, want


@pytest.mark.parametrize("row", _PLAIN, ids=[r["path"] for r in _PLAIN])
def test_corpus_round_trip_through_gr1_and_slugsin_keeps_slugs_verdicts(row):
    got, want = _round_trip(row, "slugsin")
    assert got == want, f"{row['path']}: (forall-exists, forall-forall) {got}, Slugs {want}"


@pytest.mark.slow
@pytest.mark.parametrize("row", _PLAIN, ids=[r["path"] for r in _PLAIN])
def test_corpus_round_trip_through_gr1_and_structuredslugs_keeps_slugs_verdicts(row):
    got, want = _round_trip(row, "structuredslugs")
    assert got == want


def _slugsin_files():
    """Every slugsin of the corpus; those without Slugs' integer bit names only in the slow
    run (their verdicts are checked by the round trip above)."""
    if not CORPUS.exists():
        return []
    out = []
    for p in sorted(CORPUS.rglob("*.slugsin")):
        rel = p.relative_to(CORPUS).as_posix()
        has_ints = re.search(r"@0\.\d+\.\d+", p.read_text(encoding="utf-8"))
        out.append(rel if has_ints else pytest.param(rel, marks=pytest.mark.slow))
    return out


@pytest.mark.parametrize("path", _slugsin_files())
def test_corpus_slugsin_to_gr1_is_the_same_game_on_the_values(path):
    text = (CORPUS / path).read_text(encoding="utf-8")
    try:
        read_slugsin(text, path)
    except SpeccUnsupportedError:
        pytest.skip("Slugs rejects it too (verdicts.tsv)")
    same_on_values(text, readable("slugsin", text, path))


# ---- the command line ------------------------------------------------------------------

def test_cli_convert_writes_each_format(tmp_path, capsys):
    src = ROOT / "examples" / "arbiter.gr1"
    for to in ("slugsin", "structuredslugs", "gr1"):
        out = tmp_path / f"arbiter.{to}"
        assert main(["convert", str(src), "--to", to, "-o", str(out)]) == 0
        assert f"wrote     {out} ({to})" in capsys.readouterr().err
        code = main(["check", str(out), "--json"])
        assert code == 0 and json.loads(capsys.readouterr().out)["realizable"]


def test_cli_convert_to_stdout_and_from_stdin(capsys, monkeypatch):
    import io
    monkeypatch.setattr("sys.stdin", io.StringIO("[OUTPUT]\na\n[SYS_LIVENESS]\na\n"))
    assert main(["convert", "-", "--from", "slugsin", "--to", "gr1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# converted by specc ") and "guarantee always eventually a" in out


def test_cli_convert_defines_and_errors(tmp_path, capsys):
    src = ROOT / "examples" / "arbiter.gr1"
    assert main(["convert", str(src), "--to", "slugsin", "-D", "N=5"]) == 0
    out = capsys.readouterr().out
    assert "r[5]" in out.splitlines() and "# constants: IMMEDIATE=0, N=5" in out
    assert main(["convert", str(src), "--to", "gr1", "-D", "N=5"]) == 2
    assert "-D applies to --to slugsin" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["convert", str(src), "--to", "smv"])
    assert e.value.code == 2
    bad = tmp_path / "bad.gr1"
    bad.write_text("sys y : 0..200\nguarantee always y' = 100 * y\n")
    assert main(["convert", str(bad), "--to", "structuredslugs"]) == 2
    assert "factor 100" in capsys.readouterr().err


# ---- enumerations through Slugs' formats (issue 15, item 6) ----------------------------
ENUMS = """env human : {a, b}
sys robot : {idle, help, wait}
sys lamp : bool
guarantee always human = b -> robot' = help
guarantee always robot = wait -> lamp
guarantee always eventually robot = idle
assume always eventually human = a
"""


@pytest.mark.parametrize("fmt", ["slugsin", "structuredslugs"])
def test_enumerations_survive_the_round_trip_through_slugs(fmt, tmp_path, capsys):
    src = tmp_path / "e.gr1"
    src.write_text(ENUMS)
    mid, back = tmp_path / f"e.{fmt}", tmp_path / "back.gr1"
    assert main(["convert", str(src), "--to", fmt, "-o", str(mid)]) == 0
    assert main(["convert", str(mid), "--to", "gr1", "-o", str(back)]) == 0
    capsys.readouterr()
    text = back.read_text()
    lines = text.splitlines()
    assert "env human : {a, b}" in lines and "sys robot : {idle, help, wait}" in lines
    assert "sys lamp : bool" in lines
    assert "guarantee always eventually robot = idle" in lines
    assert "assume always eventually human = a" in lines
    assert "robot' = help" in text
    assert "robot != wait" in text or "!robot = wait" in text  # as each format writes it
    assert _verdicts(parse(text, "back.gr1")) == _verdicts(parse(ENUMS, "e.gr1"))


def test_an_integer_the_comment_does_not_fit_stays_an_integer():
    # the values of a comment that names another variable, or has too few values, or
    # names that clash, are not taken; nor are they for an integer used in arithmetic
    text = ("[INPUT]\n# other : {a, b}\nx@0.0.1\n# y : {a, b}\ny@0.0.2\ny@1\n"
            "# z : {p, q}\nz@0.0.1\n# w : {lamp, q}\nw@0.0.1\n"
            "[OUTPUT]\nlamp\n[ENV_INIT]\n| ! y@0.0.2 ! y@1\n[ENV_TRANS]\n| ! y@0.0.2' ! y@1'\n"
            "[SYS_LIVENESS]\n& lamp & x@0.0.1 & y@0.0.2 & z@0.0.1 w@0.0.1\n")
    r = readable("slugsin", text, "t.slugsin")
    decls = {it.names[0]: it.type for it in r.spec.items if isinstance(it, A.VarDecl)}
    assert decls["x"] == A.TRange(A.Num(0), A.Num(1))      # the comment names `other`
    assert decls["y"] == A.TRange(A.Num(0), A.Num(2))      # three values, two names
    assert decls["z"] == A.TEnum(("p", "q"))
    assert decls["w"] == A.TRange(A.Num(0), A.Num(1))      # `lamp` is a variable
    s = ("[INPUT]\n# values 0 = a, 1 = b\nh:0...1\n[OUTPUT]\nn:0...3\n"
         "[SYS_TRANS]\nn' = h' + 1\n[SYS_LIVENESS]\nh = 1\n")
    r = readable("structuredslugs", s, "t.structuredslugs")
    decls = {it.names[0]: it.type for it in r.spec.items if isinstance(it, A.VarDecl)}
    assert decls["h"] == A.TRange(A.Num(0), A.Num(1))      # `h' + 1` is arithmetic
