"""`specc convert` between Spectra and `.gr1`, both ways, checked by meaning.

Spectra -> `.gr1`: the printed text parses back to the translation (AST for AST,
so the same game) on every supported corpus file, and keeps the file's
comments.  `.gr1` -> Spectra (`compiler/export_spectra.py`): read back, the
export is the same game, BDD for BDD, with the same verdict, on every example
and on a sample of fast corpus files (each solves in well under a second;
picked by `bench/corpus.py --families spectra`), and so is Spectra -> `.gr1`
-> Spectra; with `-m slow`, on every supported corpus file (the same game, so the
same verdict, whether or not specc solves it quickly).
"""
import csv
import pathlib
import subprocess
import sys

import pytest

from corpora import SPECTRA
from specc.compiler import classify, compile_spec, elaborate
from specc.compiler.bdd import make_backend
from specc.compiler.export_spectra import to_spectra
from specc.lang import ast as A
from specc.lang import parse
from specc.lang.printer import format_spec
from specc.lang.spectra import comment_notes, gr1_spec, parse_spectra
from specc.synth import solve

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.gr1"))

# fast corpus files, realizable and not, with the constructs the conversions rename:
# `edge` and `W` (`.gr1` keywords), negative numbers, patterns, past operators
SAMPLE = [
    "SYNTECH15/ColorSortLTL2TAG_789_ColorSort.spectra",
    "SYNTECH15/ColorSortLTL3_645_ColorSort_fixed.spectra",
    "SYNTECH15/GyroLTL_390_GyroAspect.spectra",
    "SYNTECH15/HumanoidLTL_739_Humanoid.spectra",
    "SYNTECH15/PcarLTL_394_PCar.spectra",
    "SYNTECH15/ElevatorLTL_386_Elevator.spectra",
    "SYNTECH15/unrealizable/ColorSortLTLUnrealizable2_791_ColorSort_unrealizable.spectra",
    "SYNTECH15/unrealizable/HumanoidLTL_742_Humanoid_unrealizable.spectra",
    "SYNTECH15/unrealizable/GyroUnrealizable_Var2_710_GyroAspect_unrealizable.spectra",
    "SYNTECH15/unrealizable/PcarLTL_769_PCar_fixed_unrealizable.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_145.spectra",
    "SYNTECH17/all_realizable/ConvoyCar_ConvoyCarSpec_121.spectra",
]
with open(SPECTRA / "verdicts.tsv", encoding="utf-8") as _f:
    VERDICT = {r[0]: r[1] for r in csv.reader(_f, delimiter="\t")}


def _read(path):
    return parse_spectra((SPECTRA / path).read_text(), str(SPECTRA / path))


def _parts(g) -> list:
    return [g.env_init, g.sys_init, g.rho_env, g.rho_sys,
            *[u for _n, u in g.env_justice], *[u for _n, u in g.sys_justice]]


def _same_game(a, b) -> None:
    """Specs `a` and `b` declare the same variables in the same order (names may
    differ) and have the same game, part by part."""
    bdd = make_backend("cudd")
    g1, g2 = compile_spec(a, backend=bdd), compile_spec(b, backend=bdd)
    assert [(v.owner, v.size) for v in g1.variables] == [(v.owner, v.size)
                                                         for v in g2.variables]
    rename = {}
    for v1, v2 in zip(g1.variables, g2.variables):
        for b1, b2 in zip(v1.bits, v2.bits):
            rename[b2], rename[b2 + "'"] = b1, b1 + "'"
    care = g1.dom & g1.prime(g1.dom)
    assert [bdd.rename(u, rename) & care for u in _parts(g2)] == [u & care for u in _parts(g1)]


def _realizable(spec) -> bool:
    return solve(compile_spec(spec), init="forall-exists").realizable


def _supported():
    for path, verdict in VERDICT.items():
        if verdict in ("realizable", "unrealizable"):
            try:
                spec = _read(path)
                classify(elaborate(spec))
            except Exception:  # the unsupported and invalid files: test_spectra.py
                continue
            yield path, spec


# ---- Spectra -> .gr1 -------------------------------------------------------------------

@pytest.mark.slow
def test_printed_gr1_parses_back_to_the_translation_on_the_whole_corpus():
    n = 0
    for path, spec in _supported():
        g = gr1_spec(spec)
        assert parse(format_spec(g), "x.gr1").items == g.items, path
        n += 1
    assert n >= 216


@pytest.mark.parametrize("path", SAMPLE, ids=[p.split("/")[-1] for p in SAMPLE])
def test_gr1_of_a_spectra_file_is_its_game(path):
    spec = _read(path)
    back = parse(format_spec(gr1_spec(spec)), "x.gr1")
    _same_game(spec, back)
    assert ("realizable" if _realizable(back) else "unrealizable") == VERDICT[path]


def test_gr1_names_that_are_keywords_are_renamed():
    spec = parse_spectra("module M\nenv boolean edge;\nsys boolean W;\nsys boolean edge_;\n"
                         "gar p{Int(0..1) i}: G W | edge | edge_ | -1 < i;\n", "k.spectra")
    text = format_spec(gr1_spec(spec))
    assert "env edge__2 : bool" in text and "sys W_ : bool" in text
    assert "guarantee p_0: always W_ | edge__2 | edge_ | -1 < 0" in text
    parse(text, "k.gr1")


def test_comments_go_before_the_item_written_after_them():
    text = ("module M // the module\n/* block\n * two */\nenv boolean e; -- input\n"
            "// the goal\ngar GF e;\n// end\n")
    spec = parse_spectra(text, "c.spectra")
    notes, footer = comment_notes(spec, text)
    # a comment at the end of an item's line goes with that item
    assert notes == {0: ["the module", "block", "two", "input"], 1: ["the goal"]}
    assert footer == ["end"]


def test_cli_converts_spectra_to_gr1_with_its_comments(tmp_path):
    src = SPECTRA / SAMPLE[0]
    out = tmp_path / "c.gr1"
    p = subprocess.run([sys.executable, "-m", "specc", "convert", str(src), "--to", "gr1",
                        "-o", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    assert "(spectra; sha256" in text and "\n# only one motors moves at a time\n" in text
    p = subprocess.run([sys.executable, "-m", "specc", "check", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0 and "REALIZABLE" in p.stdout, p.stderr


# ---- .gr1 -> Spectra -------------------------------------------------------------------

def _through_spectra(spec):
    return parse_spectra(to_spectra(classify(elaborate(spec))), "exported.spectra")


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_examples_through_spectra_are_the_same_game(path):
    spec = parse(path.read_text(), str(path))
    back = _through_spectra(spec)
    _same_game(spec, back)
    assert _realizable(back) == _realizable(spec)


@pytest.mark.parametrize("path", SAMPLE, ids=[p.split("/")[-1] for p in SAMPLE])
def test_spectra_through_gr1_and_back_is_the_same_game(path):
    spec = _read(path)
    gr1 = parse(format_spec(gr1_spec(spec)), "x.gr1")
    back = _through_spectra(gr1)
    _same_game(spec, back)
    assert ("realizable" if _realizable(back) else "unrealizable") == VERDICT[path]


@pytest.mark.slow
def test_every_supported_corpus_file_round_trips_to_the_same_game():
    """Spectra -> `.gr1` -> Spectra on every supported corpus file: the same game, BDD
    for BDD, as the file (so the same verdict under every reading, solved or not)."""
    n = 0
    for path, spec in _supported():
        gr1 = parse(format_spec(gr1_spec(spec)), "x.gr1")
        _same_game(spec, _through_spectra(gr1))
        n += 1
    assert n >= 216


def test_spectra_export_escapes_keywords_and_flattens_arrays():
    spec = parse("env asm : bool\nsys a[0..1] : 0..3\nsys m : {ini, OK}\n"
                 "guarantee always a[0]' = a[1] + 1 | asm\nguarantee always m = OK\n", "e.gr1")
    text = to_spectra(classify(elaborate(spec)))
    assert "env boolean ^asm;" in text and "sys Int(0..3) a_0;" in text
    # `ini` is a Spectra keyword: the enumeration is written as its value indices
    assert "sys Int(0..1) m;" in text and "values 0 = ini, 1 = OK" in text
    assert "gar G ((next(a_0) = (a_1 + 1)) | ^asm);" in text
    _same_game(spec, parse_spectra(text, "e.spectra"))


def test_spectra_export_keeps_enumerations_by_name():
    spec = parse("env c : {RED, GREEN}\nsys d : {RED, GREEN}\n"
                 "guarantee always d' = c & d != GREEN\n", "n.gr1")
    text = to_spectra(classify(elaborate(spec)))
    assert "sys {RED, GREEN} d;" in text and "(next(d) = c)" in text and "(d != GREEN)" in text
    _same_game(spec, parse_spectra(text, "n.spectra"))


def test_cli_converts_gr1_to_spectra(tmp_path):
    out = tmp_path / "arbiter.spectra"
    p = subprocess.run([sys.executable, "-m", "specc", "convert",
                        str(ROOT / "examples" / "arbiter.gr1"), "--to", "spectra", "-D", "N=3",
                        "-o", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    assert text.startswith("// .spectra written by specc") and "module arbiter" in text
    p = subprocess.run([sys.executable, "-m", "specc", "check", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0 and "REALIZABLE" in p.stdout, p.stderr


def test_escaped_keywords_are_names_in_spectra():
    # Spectra's `^` makes a keyword a name: `^S` is the variable S, not SINCE
    spec = parse_spectra("module M\nenv boolean ^H;\nsys boolean ^S;\n"
                         "gar G next(^S) = ^H;\n", "esc.spectra")
    assert [i.names for i in spec.items if isinstance(i, A.VarDecl)] == [("H",), ("S",)]
    assert _realizable(spec)
