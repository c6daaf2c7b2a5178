"""The Spectra importer: its parser, its translation, and agreement with the SYNTECH corpus.

`tests/corpus/spectra/verdicts.tsv` states the verdict of each benchmark spec (by
the folder Spectra's authors put it in; Spectra's reading of initial conditions is
specc's `forall-exists`).  Every file either gets that verdict or a located
`unsupported` error naming the construct (listed in UNSUPPORTED); the one spec that
is not valid Spectra is listed in INVALID.  Specs that take more than a second to
check are marked slow (`-m slow`, SLOW); the default run checks the other verdicts
(149 of the 216 supported files).
"""
import csv
import json
import subprocess
import sys
import textwrap

import pytest

from corpora import SPECTRA
from specc.compiler import classify, compile_spec, elaborate
from specc.lang import ast as A
from specc.lang.errors import SpeccError, SpeccNameError, SpeccSyntaxError, SpeccUnsupportedError
from specc.lang.formats import format_for, parse_as
from specc.lang.spectra import parse_spectra
from specc.synth import solve


with open(SPECTRA / "verdicts.tsv", encoding="utf-8") as _f:
    ALL_ROWS = [tuple(r) for r in csv.reader(_f, delimiter="\t")][1:]
# the parametric AMBA has no stated verdict: it is read, not compared
ROWS = [r for r in ALL_ROWS if r[1] in ("realizable", "unrealizable")]

# file -> words of the `unsupported` message it must get
_WEIGHT = "`weight` (energy games)"
UNSUPPORTED = {
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_321.spectra": _WEIGHT,
    "SYNTECH17/all_realizable/Elevator_cmp_EqualFloorsNoGF_321.spectra": _WEIGHT,
    "SYNTECH17/all_realizable/Elevator_cmp_EqualFloorsWithGF_321.spectra": _WEIGHT,
    "SYNTECH17/all_realizable/Elevator_cmp_FavoriteFloor3NoGF_321.spectra": _WEIGHT,
    "SYNTECH17/all_realizable/Elevator_cmp_FavoriteFloor3WithGF_321.spectra": _WEIGHT,
    "SYNTECH15/unrealizable/HumanoidLTL_713_Humanoid_unrealizable.spectra":
        "assumption may not read the next value of system variable `next_head`",
    "SYNTECH15/unrealizable/HumanoidLTL_NotRealizable2_879_Humanoid_unrealizable.spectra":
        "assumption may not read the next value of system variable `next_head`",
    "SYNTECH15/unrealizable/HumanoidLTL_NotRealizable2_884_Humanoid_unrealizable.spectra":
        "assumption may not read the next value of system variable `next_head`",
    "SYNTECH17/all_realizable/roboticarm_Robot_223.spectra":
        "assumption may not read the next value of system variable `aColor`",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_162.spectra":
        "initial condition reads next values; add `G`, or drop `next`",
}
# not valid Spectra: it calls `Pred(...)`, which it never declares (a truncated
# `existsPred`); Spectra's own linker rejects it just the same
INVALID = {"SYNTECH17/all_realizable/roboticarm_Robot_304.spectra": "`Pred` is not a predicate"}

# the specs whose check takes over a second of specc's own phases (parse, compile,
# fixpoint) in `python3 bench/corpus.py --families spectra` on this project's 2-core
# machine, now or at the start of session 5, and those that took over 120 s: their
# verdicts run with `-m slow`; the default run solves every other supported file
SLOW = {
    "SYNTECH15/ColorSortLTL3_682_ColorSort_fixed.spectra",
    "SYNTECH15/ColorSortLTL3_687_ColorSort_fixed.spectra",
    "SYNTECH15/ColorSortLTL3_688_ColorSort_fixed.spectra",
    "SYNTECH15/V2-SelfParkingSmartCarLTL_947_AspectLTLAspect.spectra",
    "SYNTECH15/V2-SelfParkingSmartCarLTL_965_AspectLTLAspect.spectra",
    "SYNTECH15/V3-SelfParkingSmartCarLTL_943_AspectLTLAspect.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttleWithTechnicalJob_275.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_158.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_160.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_161.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_214.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_221.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_242.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_120.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_156.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_181.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_318.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_55.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_71.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_80.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_beckup_Elevator_118.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_beckup_Elevator_72.spectra",
    "SYNTECH17/all_realizable/ExitModule_ParkingSpec_194.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpecNoManualWithButtonRealizable_286.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpecNoManualWithOutButtonRealizable_286.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_148.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_151.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_197.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_202.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_209.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_210.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_211.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_212.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_248.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_254.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_257.spectra",
    "SYNTECH17/all_realizable/SimpleVehicle_VehicleSpec_272.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_122.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_226.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_228.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_229.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_230.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_233.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_235.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_236.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_237.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_238.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_241.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_256.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_289.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_313.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_76.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_82.spectra",
    "SYNTECH17/all_realizable/roboticarm_Robot_87.spectra",
    "SYNTECH17/all_realizable/trunk_spectraExperiments_Elevator_cmp_Elevator_281.spectra",
    "SYNTECH17/all_realizable/trunk_spectraExperiments_Elevator_cmp_Elevator_314.spectra",
    "SYNTECH17/all_unrealizable/AirportShuttleProject_AirportShuttle1_AirportShuttleWithTechnicalJobUnrealizable_283.spectra",
    "SYNTECH17/all_unrealizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_143.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_58.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_59.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_60.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_62.spectra",
    "SYNTECH17/all_unrealizable/SimpleVehicle_VehicleSpecNoManualWithButtonUnealizable_286.spectra",
    "SYNTECH17/all_unrealizable/SimpleVehicle_VehicleSpecNoManualWithOutButtonUnealizable_286.spectra",
    "SYNTECH17/all_unrealizable/SimpleVehicle_VehicleSpec_139.spectra",
    "SYNTECH17/all_unrealizable/roboticarm_Robot_224.spectra",
    "SYNTECH17/all_unrealizable/roboticarm_Robot_312.spectra",
}
# a stated verdict the spec's own text contradicts: its monitor `currentFloor`
# (`G floor1 <-> currentFloor = 1`, ...) has no value between floors, so the lift may
# never leave floor 0 and cannot answer a call (W027; the test below shows that the
# same spec with `->` for `<->` gets the stated verdict)
DISAGREE = {"SYNTECH17/all_realizable/Elevator_cmp_Elevator_54.spectra":
            "its monitor `currentFloor` has no value between floors (W027)"}
# the files whose monitors have no value somewhere the rest of the spec allows (W027)
INCOMPLETE_MONITORS = {
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_158.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_160.spectra",
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_221.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_54.spectra",
    "SYNTECH17/all_unrealizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_143.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_58.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_59.spectra",
}


def _read(path):
    return parse_spectra((SPECTRA / path).read_text(), str(SPECTRA / path))


def test_corpus_is_complete():
    assert len(ROWS) == 227
    assert sum(1 for _p, v in ROWS if v == "realizable") == 184
    assert set(UNSUPPORTED) | set(INVALID) <= {p for p, _v in ROWS}


def test_at_least_95_percent_supported():
    supported = len(ROWS) - len(UNSUPPORTED) - len(INVALID)
    assert supported / len(ROWS) >= 0.95, supported


@pytest.mark.parametrize("path", sorted(UNSUPPORTED))
def test_unsupported_is_located_and_named(path):
    with pytest.raises(SpeccUnsupportedError) as info:
        classify(elaborate(_read(path)))
    e = info.value
    assert UNSUPPORTED[path] in e.message
    assert e.loc is not None and e.loc.line > 0 and e.loc.file.endswith(path.split("/")[-1])


@pytest.mark.parametrize("path", sorted(INVALID))
def test_invalid_spec_is_a_located_name_error(path):
    with pytest.raises(SpeccNameError) as info:
        classify(elaborate(_read(path)))
    assert INVALID[path] in info.value.message and info.value.loc.line > 0


@pytest.mark.slow
def test_every_supported_file_reads_and_classifies():
    """The front end over the whole corpus (fast): parse, translate, elaborate, classify."""
    for path, _v in ALL_ROWS:
        if path in UNSUPPORTED or path in INVALID:
            continue
        classify(elaborate(_read(path)))


def _params():
    for path, verdict in ROWS:
        if path in UNSUPPORTED or path in INVALID:
            continue
        marks = [pytest.mark.slow] if path in SLOW else []
        if path in DISAGREE:
            marks.append(pytest.mark.xfail(strict=True, reason=DISAGREE[path]))
        yield pytest.param(path, verdict, marks=marks, id=path.split("/")[-1])


@pytest.mark.parametrize("path,verdict", list(_params()))
def test_verdict_agrees_with_spectra(path, verdict):
    sol = solve(compile_spec(_read(path)), init="forall-exists", keep_iterates=False)
    assert ("realizable" if sol.realizable else "unrealizable") == verdict


def _w027(path):
    return [w for w in compile_spec(_read(path)).warnings if w.code == "W027"]


def test_elevator_54_is_unrealizable_because_of_its_monitor():
    path = "SYNTECH17/all_realizable/Elevator_cmp_Elevator_54.spectra"
    (w,) = _w027(path)
    assert w.message == ("no value of the monitor `currentFloor` satisfies its constraints "
                         "when aboveTheGround=8") and w.loc.line == 76
    text = (SPECTRA / path).read_text()
    fixed = text.replace("G floor0<->(currentFloor=0);", "G floor0->(currentFloor=0);")
    for k in (1, 2, 3):
        fixed = fixed.replace(f"G floor{k}<->(currentFloor={k});",
                              f"G floor{k}->(currentFloor={k});")
    assert fixed.count("->(currentFloor=") == 4
    spec = parse_spectra(fixed, str(SPECTRA / path))
    game = compile_spec(spec)
    assert not [w for w in game.warnings if w.code == "W027"]
    assert solve(game, init="forall-exists").realizable


@pytest.mark.parametrize("path", [
    "SYNTECH17/all_realizable/AirportShuttleProject_AirportShuttle1_AirportShuttle_221.spectra",
    "SYNTECH17/all_unrealizable/Elevator_cmp_Elevator_58.spectra",
    "SYNTECH17/all_realizable/Elevator_cmp_Elevator_42.spectra",
], ids=lambda p: p.split("/")[-1])
def test_incomplete_monitors_in_the_corpus(path):
    assert bool(_w027(path)) is (path in INCOMPLETE_MONITORS)


@pytest.mark.slow
def test_incomplete_monitors_over_the_whole_corpus():
    found = set()
    for path, _v in ALL_ROWS:
        if path not in UNSUPPORTED and path not in INVALID and \
                "monitor" in (SPECTRA / path).read_text() and _w027(path):
            found.add(path)
    assert found == INCOMPLETE_MONITORS


@pytest.mark.parametrize("monitor,warned", [
    # between floors no value: `<->` where `->` was meant
    ("G (h = 0 <-> f = 0) & (h = 2 <-> f = 1);", "when h=1"),
    ("G h = 0 -> f = 0;\n G h = 2 -> f = 1;", None),
    # two cases at once
    ("G up -> next(f) = 1;\n G !up & h = 0 -> next(f) = 0;\n G h = 2 -> next(f) = 0;",
     "when up=true, h=2"),
])
def test_monitor_completeness(monitor, warned):
    text = f"""
        module M
        env boolean up;
        sys Int(0..2) h;
        monitor Int(0..1) f {{
          f = 0;
          {monitor}
        }}
        gar G up -> next(h) = 2;
        gar G !up -> next(h) = 0;
    """
    found = [w for w in compile_spec(_spec(text)).warnings if w.code == "W027"]
    if warned is None:
        assert not found
    else:
        (w,) = found
        assert w.message.startswith("no value of the monitor `f`") and \
            w.message.endswith(warned) and w.loc.line == 5


def test_monitor_without_an_initial_value():
    text = """
        module M
        env boolean e;
        sys boolean s;
        monitor boolean m {
          m <-> e;
          !m;
          G next(m) <-> next(e);
        }
        gar G s;
    """
    (w,) = [w for w in compile_spec(_spec(text)).warnings if w.code == "W027"]
    assert w.message == "the monitor `m` has no initial value when e=true"


# ---- the parser and the translation, construct by construct -------------------------

def _spec(text, tmp_path=None, name="t.spectra"):
    text = textwrap.dedent(text)
    if tmp_path is None:
        return parse_spectra(text, name)
    f = tmp_path / name
    f.write_text(text)
    return parse_spectra(text, str(f))


def _verdict(text, tmp_path=None) -> bool:
    return solve(compile_spec(_spec(text, tmp_path)), init="forall-exists").realizable


def _props(spec):
    return [i for i in spec.items if isinstance(i, A.Prop)]


def _vars(spec):
    return {n: i for i in spec.items if isinstance(i, A.VarDecl) for n in i.names}


def test_format_by_extension_and_name():
    assert format_for("x/y.spectra") == "spectra"
    spec = parse_as("spectra", "module M\nenv boolean e;\ngar G e -> next(e);\n", "m")
    assert isinstance(spec, A.Spec)


def test_variables_types_and_arrays():
    spec = _spec("""
        module M
        type Color = {RED, GREEN};
        define N := 3;
        env Color c;
        sys Int(0..N) x;
        aux boolean[2] a;
        input boolean i;
        output {ON, OFF} o;
        gar x = 0;
    """)
    v = _vars(spec)
    assert v["c"].owner == "env" and v["c"].type.values == ("RED", "GREEN")
    assert v["i"].owner == "env" and v["o"].owner == "sys" and v["a"].owner == "sys"
    assert len(v["a"].dims) == 1
    assert any(isinstance(i, A.ConstDecl) and i.name == "N" for i in spec.items)


def test_property_kinds():
    spec = _spec("""
        module M
        env boolean e;
        sys boolean s;
        asm ini !e;
        asm e;
        gar safe: G s -> next(!s);
        gar trans s | !s;
        gar GF s;
        gar alwEv !s;
        gar alw s | e;
    """)
    p = _props(spec)
    assert [x.init for x in p[:2]] == [True, True] and p[2].name == "safe"
    assert isinstance(p[2].body, A.Temporal) and p[2].body.op == "G"
    assert p[4].body.expr.op == "F" and p[5].body.expr.op == "F"
    assert isinstance(p[6].body, A.Binary) and p[6].body.op == "&"   # init & G next


def test_precedence_follows_spectra():
    spec = _spec("""
        module M
        sys boolean a; sys boolean b; sys boolean c; sys Int(0..9) x;
        gar !a = b;
        gar a -> b -> c;
        gar x + 1 mod 3 = 0;
        gar a implies b iff c;
    """)
    p = [x.body for x in _props(spec)]
    assert p[0] == A.Binary("=", A.Unary("!", A.Name("a")), A.Name("b"))
    assert p[1] == A.Binary("->", A.Name("a"), A.Binary("->", A.Name("b"), A.Name("c")))
    assert p[2].left == A.Binary("%", A.Binary("+", A.Name("x"), A.Num(1)), A.Num(3))
    assert p[3] == A.Binary("->", A.Name("a"), A.Binary("<->", A.Name("b"), A.Name("c")))


def test_prev_becomes_a_monitor_variable():
    spec = _spec("""
        module M
        env boolean e;
        sys boolean s;
        gar G s <-> PREV(e);
        gar G Y(e) -> s;
        gar PREV(e) | s;
    """)
    prevs = [n for n in _vars(spec) if n.startswith("prev_")]
    assert len(prevs) == 1   # the same PREV(e) is one variable
    # in an initial condition PREV(e) is false
    assert _props(spec)[-1].body == A.Binary("|", A.BoolLit(False), A.Name("s"))
    assert _verdict("""
        module M
        env boolean e;
        sys boolean s;
        gar G s <-> PREV(e);
    """)
    # the system cannot predict e
    assert not _verdict("""
        module M
        env boolean e;
        sys boolean s;
        gar G next(s) <-> PREV(next(e)) & e;
        gar G PREV(s) <-> e;
    """)


@pytest.mark.parametrize("formula,realizable", [
    ("G s <-> O(e)", True),           # once: remembered
    ("G s <-> H(e)", True),           # historically
    ("G s <-> (e SINCE f)", True),
    ("G s <-> (e TRIGGERED f)", True),
    ("G PREV(s) <-> e", False),       # s would have to predict e
])
def test_past_operators(formula, realizable):
    assert _verdict(f"""
        module M
        env boolean e;
        env boolean f;
        sys boolean s;
        gar {formula};
    """) is realizable


def test_once_is_translated_like_spectra():
    spec = _spec("""
        module M
        env boolean e;
        sys boolean s;
        gar G s -> O(e);
    """)
    (name,) = [n for n in _vars(spec) if n.startswith("once_")]
    aux = [p.body for p in _props(spec)][:2]
    assert aux[0] == A.Binary("<->", A.Name(name), A.Name("e"))
    assert aux[1] == A.Temporal("G", A.Binary("<->", A.Next(A.Name(name)), A.Binary(
        "|", A.Name(name), A.Next(A.Name("e")))))


def test_pattern_import_by_relative_path(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "P.spectra").write_text(textwrap.dedent("""
        module P
        pattern respondsTo(trigger, response) {
          var boolean responded;
          responded;
          G (next(responded) iff (response or responded and !trigger));
          GF (responded);
        }
    """))
    (tmp_path / "spec").mkdir()
    text = """
        import "../lib/P.spectra"
        module M
        env boolean req;
        sys boolean grant;
        gar answer: respondsTo(req, grant);
    """
    spec = _spec(text, tmp_path / "spec")
    v = _vars(spec)
    (aux,) = [n for n in v if n.startswith("respondsTo_responded")]
    assert v[aux].owner == "sys"
    justice = [p for p in _props(spec) if p.name == "answer"]
    assert len(justice) == 1 and justice[0].body.expr.op == "F"
    assert _verdict(text, tmp_path / "spec")


def test_pattern_in_an_assumption_keeps_its_justice_with_the_environment():
    text = """
        module M
        env boolean req;
        sys boolean grant;
        asm respondsTo(grant, req);
        gar GF req;
        pattern respondsTo(trigger, response) {
          var boolean responded;
          responded;
          G (next(responded) iff (response or responded and !trigger));
          GF (responded);
        }
    """
    spec = _spec(text)
    assert [p.kind for p in _props(spec)].count("assume") == 1
    assert _verdict(text)  # granting forever makes the environment send req
    assert not _verdict(text.replace("asm respondsTo(grant, req);", ""))


def test_missing_import_is_located(tmp_path):
    with pytest.raises(SpeccError) as info:
        _spec('import "nope.spectra"\nmodule M\nenv boolean e;\n', tmp_path)
    assert info.value.loc.line == 1 and "nope.spectra" in info.value.message


def test_monitor_predicate_and_parametric_property():
    text = """
        module M
        define MAX := 2;
        env boolean[3] req;
        sys Int(0..MAX) at;
        predicate here(Int(0..MAX) i): at = i;
        monitor boolean seen {
          !seen;
          G next(seen) = (seen | req[0]);
        }
        gar serve{Int(0..MAX) i}: G req[i] -> next(here(i)) | next(seen);
        gar forall i in Int(0..MAX) . here(i) -> at = i;
    """
    spec = _spec(text)
    names = [p.name for p in _props(spec) if p.name]
    assert names == ["serve[0]", "serve[1]", "serve[2]"]
    assert any(isinstance(i, A.DefineDecl) and i.name == "here" and i.params == ("i",)
               for i in spec.items)
    assert _vars(spec)["seen"].owner == "sys"
    assert not _verdict(text)   # two requests at once cannot both be served next


def test_enumerations_compare_by_declaration_order():
    text = """
        module M
        type Level = {LOW, MID, HIGH};
        env Level e;
        sys Level s;
        gar G s >= e;
        gar G next(s) > LOW;
    """
    assert _verdict(text)
    assert not _verdict(text.replace("next(s) > LOW", "next(s) < e"))


def test_initial_assumption_over_system_variables_is_existential():
    # Spectra: forall env. (ini_env -> exists sys. ini_sys & win), ini_env over all
    # variables; `asm !s` with s a system variable only says some s is false
    text = """
        module M
        env boolean e;
        sys boolean s;
        asm e & !s;
        gar s;
        gar G e;
    """
    assert not _verdict(text)   # e is not promised after the first step
    assert _verdict(text.replace("gar G e;", "gar G s | !s;"))


@pytest.mark.parametrize("text,what,line,col", [
    ("module M\nweight w: 1 true;\n", "`weight` (energy games)", 2, 1),
    ("module M\nsys boolean s;\ngar GE s;\n", "existential guarantee `GE`", 3, 5),
    ("module M\nsys boolean s;\ngar trig [s] |=> [s];\n", "`trig`", 3, 5),
    ("module M\nsys boolean s;\nregexp r := [s];\n", "`regexp`", 3, 1),
    ("module M\nsys boolean[2] a;\ngar a.all;\n", "aggregate `.all`", 3, 7),
])
def test_unsupported_constructs_are_named_and_located(text, what, line, col):
    with pytest.raises(SpeccUnsupportedError) as info:
        parse_spectra(text, "u.spectra")
    assert what in info.value.message
    assert (info.value.loc.line, info.value.loc.column) == (line, col)


@pytest.mark.parametrize("method,realizable", [
    ("overflow: keep;", True),      # at 2 a tick keeps 2
    ("overflow: modulo;", True),    # at 2 a tick goes round to 0
    ("overflow: false;", False),    # at 2 a tick has no next value: the system loses
    ("", False),                    # Spectra's default is `false`
])
def test_counter_overflow(method, realizable):
    text = f"""
        module M
        env boolean tick;
        sys boolean full;
        counter n(0..2) {{
          n = 0;
          inc: tick;
          {method}
        }}
        gar G full <-> n = 2;
    """
    assert _verdict(text) is realizable


def test_counter_is_translated_like_spectra():
    spec = _spec("""
        module M
        env boolean up;
        env boolean down;
        env boolean clear;
        sys boolean low;
        counter n(0..3) {
          n = 0;
          inc: up;
          dec: down;
          reset: clear;
          underflow: keep;
        }
        gar G low <-> n = 0;
    """)
    assert _vars(spec)["n"].owner == "sys"
    bodies = [p.body for p in _props(spec)]
    # ini, inc, dec, reset, the counter keeps its value otherwise, then the guarantee
    assert len(bodies) == 6 and bodies[0] == A.Binary("=", A.Name("n"), A.Num(0))
    assert bodies[4].expr.right == A.Binary("=", A.Next(A.Name("n")), A.Name("n"))
    text = """
        module M
        env boolean up;
        env boolean clear;
        sys boolean low;
        counter n(0..3) { n = 0; inc: up; reset: clear; overflow: keep; }
        asm G !(up & clear);
        gar G low <-> n = 0;
        gar GF low;
    """
    assert not _verdict(text)   # the environment never clears
    assert _verdict(text.replace("asm G !(up & clear);",
                                 "asm G !(up & clear);\nasm GF clear;"))
    # inc and reset at once ask for n + 1 and 0: the system loses unless n is 3 and keeps
    assert not _verdict(text.replace("asm G !(up & clear);", "asm GF clear;"))


@pytest.mark.parametrize("text,line,col", [
    ("module M\nsys boolean s\ngar s;\n", 3, 1),         # missing `;`
    ("env boolean e;\n", 1, 1),                          # no module
    ("module M\ngar G (s;\n", 2, 9),
])
def test_syntax_errors_are_located(text, line, col):
    with pytest.raises(SpeccSyntaxError) as info:
        parse_spectra(text, "s.spectra")
    assert (info.value.loc.line, info.value.loc.column) == (line, col)


def test_cli_check_reads_spectra_by_extension(tmp_path):
    f = tmp_path / "m.spectra"
    f.write_text("module M\nenv boolean e;\nsys boolean s;\ngar G next(s) <-> next(e);\n")
    out = subprocess.run([sys.executable, "-m", "specc", "check", str(f), "--json"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["realizable"] is True
    bad = tmp_path / "w.spectra"
    bad.write_text("module M\nweight w: 1 true;\n")
    out = subprocess.run([sys.executable, "-m", "specc", "check", "--from", "spectra",
                          str(bad)], capture_output=True, text=True)
    assert out.returncode == 2 and "w.spectra:2:1: unsupported[E070]: `weight`" in out.stderr
