"""Messages (issue 12, item 4): codes, short headlines, suggestions, `specc explain`, and
the witness that `check` and `synth` share.

- every code a module uses is in the registry `specc.lang.codes`, every SpeccError
  class and every Diagnostic has one, and the headlines of the examples are short;
- the exact headline and location of each message this part touched: misspelt
  keywords, C operators, enumeration values, the HSR warnings, error JSON;
- `specc explain` for a known and an unknown code, `check --explain`;
- the witness: the least failing initial state in spec order, checked against the
  explicit oracle (tests/oracle.py), the same line in `check` and `synth`, and
  labelled inputs and outputs under `--init robotics`.
"""
from __future__ import annotations

import ast
import json
import pathlib
import re

import pytest
from hypothesis import HealthCheck, given, settings

import oracle
import specgen
from specc.cli import main
from specc.compiler import compile_text
from specc.lang import SpeccError, parse
from specc.lang.codes import CODES
from specc.synth import solve

ROOT = pathlib.Path(__file__).resolve().parent.parent
HSR = ROOT / "examples" / "hsr_delivery.gr1"
PACKAGE_DIRS = ("lang", "compiler", "synth", "codegen", "testing", "runtime", "planners", "specc")
CODE_RE = re.compile(r"""\bcode\s*=\s*["']([A-Z]\d{3})["']""")


def _sources():
    for d in PACKAGE_DIRS:
        yield from sorted((ROOT / d).rglob("*.py"))


def _error(text: str, file: str = "bad.gr1") -> SpeccError:
    """The error compiling `text` raises (parse, elaborate, classify, bit-blast)."""
    with pytest.raises(SpeccError) as info:
        compile_text(text, file)
    return info.value


def _head(err: SpeccError) -> str:
    return err.render().split("\n")[0]


# ---- the registry ------------------------------------------------------------------------

def test_every_code_in_the_source_is_registered():
    used = {}
    for path in _sources():
        for code in CODE_RE.findall(path.read_text(encoding="utf-8")):
            used.setdefault(code, path.relative_to(ROOT))
    assert len(used) > 40  # the grep sees the codes (E0xx at raise sites, class defaults)
    missing = {c: str(p) for c, p in used.items() if c not in CODES}
    assert not missing, missing
    for code, entry in CODES.items():
        assert re.fullmatch(r"[EW]\d{3}", code) and entry.code == code
        assert entry.title and "\n" not in entry.title and len(entry.text) > 40, code


def test_every_diagnostic_passes_a_code():
    """A `Diagnostic(...)` without `code=` would show the placeholder W000 (no entry)."""
    bare = []
    for path in _sources():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Diagnostic"
                    and len(node.args) < 3 and not any(k.arg == "code" for k in node.keywords)):
                bare.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not bare, bare


def test_every_error_class_has_a_registered_code():
    import importlib
    for path in _sources():
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts if rel.parts[0] == "specc" else ("specc",) + rel.parts
        if parts[-1] in ("__main__",) or "sea" in parts and "plots" in parts:
            continue
        importlib.import_module(".".join(p for p in parts if p != "__init__"))
    seen, todo = set(), [SpeccError]
    while todo:
        cls = todo.pop()
        seen.add(cls)
        todo.extend(c for c in cls.__subclasses__() if c not in seen)
    assert len(seen) > 20
    for cls in seen:
        assert cls.code in CODES, (cls.__module__, cls.__name__, cls.code)


def test_headlines_of_the_examples_are_short(capsys):
    """Every warning of every bundled example renders a headline under 120 characters."""
    heads = []
    for path in sorted((ROOT / "examples").glob("*.gr1")):
        main(["check", str(path)])
        err = capsys.readouterr().err
        heads += [line for line in err.split("\n") if "warning[" in line or "error[" in line]
    assert heads  # the HSR example warns
    for head in heads:
        # the file name is absolute here; the headline a user sees names it as typed
        shown = head.replace(str(ROOT) + "/", "")
        assert len(shown) < 120, shown


# ---- every headline under 120 characters (issue 12, item 4) -------------------------------
# Each error path of the parser, the GR(1) classifier (E050, E029) and the Slugs and
# Spectra readers, driven by a small spec with ordinary names in a file of an ordinary
# name; the headline is the first line of the rendering, location and code included.

G, SS, SI, SP = "gr1", "structuredslugs", "slugsin", "spectra"
D = "env door_open : bool\nsys arm_moving : bool\n"
HEADLINE_CASES = [
    # compiler/temporal.py: E050 and E029
    (G, "sys p : bool\nguarantee always X X p\n", "`X` applies here"),
    (G, "sys p, q : bool\nguarantee always (p -> p U q)\n", "nested inside `always`"),
    (G, "sys x : bool\nguarantee init x'\n", "an `init` condition"),
    (G, "env a : bool\nguarantee a'\n", "outside `always`"),
    (G, "env p : bool\nguarantee F G p\n", "persistence"),
    (G, "sys p : bool\nguarantee F p'\n", "`F p` needs a state formula"),
    (G, "sys p, q : bool\nguarantee F (p U q)\n", "the temporal operator"),
    (G, "sys p, q : bool\nguarantee p U F q\n", "`U` needs state formulas"),
    (G, "sys p : bool\nguarantee X X p\n", "`X` at the top level"),
    (G, D + "guarantee G door_open | G arm_moving\n", "under a Boolean operator"),
    (G, "sys p : bool\nguarantee G F G p\n", "`G F G ...`"),
    (G, "sys p, q : bool\nguarantee G (F p | F q)\n", "`F p | F q`"),
    (G, "sys p, q : bool\nguarantee G (F p -> F q)\n", "`G (p -> F q)` needs"),
    (G, D + "guarantee G F door_open -> G F arm_moving\n", "`GF p -> GF q`"),
    (G, D + "assume G F arm_moving -> G F door_open\n", "in an assumption"),
    (G, D + "guarantee always eventually door_open -> always eventually arm_moving\n",
     "`GF p -> GF q`"),
    (G, D + "assume init door_open & arm_moving\n", "an initial assumption"),
    (G, D + "assume always door_open -> arm_moving'\n", "may not read the next value"),
    # lang/parser.py
    (G, D + "guarantee always door_open arm_moving\n", "expected an operator"),
    (G, D + "guarantee always door_open -> arm_moving)\n", "a declaration or a property"),
    (G, "forall i in 1..3 {\n", "a declaration, a property or '}'"),
    (G, "env door_open :\n", "expected a type"),
    (G, D + "guarantee always door_open = 1;\n", "unexpected character ';'"),
    (G, D + "guarantee always door_open $ arm_moving\n", "unexpected character '$'"),
    (G, D + "gaurantee always door_open\n", "did you mean `guarantee`"),
    (G, D + "guarantee always door_open == arm_moving\n", "`==` is not an operator"),
    (G, "sys x : 0..3\nguarantee " + "!" * 210 + "x = 1\n", "nests more than"),
    # lang/slugs/slugsin.py
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n& door_open arm_moving\n", "not declared before"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n& door_open\n", "ends too early"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n  door_open door_open\n", "stray text"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n$ 2 door_open ? 2\n", "not defined yet"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n| door_open ? 0\n", "outside any buffer"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n$ 0\n", "no elements"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n$ door_open\n", "number of buffer elements"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n? door_open\n", "index of a buffer element"),
    (SI, "[INPUT]\ndoor_open\n[SYS_INIT]\n$2 door_open\n", "write `$ 2`"),
    (SI, "door_open\n[INPUT]\n", "before the first section"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUTS]\narm\n", "did you mean [OUTPUT]"),
    (SI, "[INPUT]\ndoor_open\n[GUARANTEES_OF_THE_ROBOT_ARM_CELL]\narm\n", "unknown section"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT_S]\narm\n", "--IROSfastslow"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT_B]\narm\n", "interleaving"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT]\ndoor_open'\n", "clashes"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT]\narm_moving\n[ENV_INIT]\n| door_open arm_moving\n",
     "[ENV_INIT] may read"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT]\narm_moving\n[SYS_INIT]\narm_moving'\n",
     "cannot read next values"),
    (SI, "[INPUT]\ndoor_open\n[OUTPUT]\narm_moving\n[ENV_TRANS]\n| door_open' arm_moving'\n",
     "may not read next outputs"),
    # lang/slugs/structuredslugs.py
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx - 1 = 0\n", "subtraction"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\n2 * x = 0\n", "multiplication"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx LEASTSIGNIFICANTBITOVERWRITES 1 = 0\n",
     "LEASTSIGNIFICANTBITOVERWRITES"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\n<> door_open\n", "temporal operator"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\ndoor_open U door_open\n", "until"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\ndoor_open ^ door_open\n", "`^` is not translated"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\ndoor_open + 1 = 2\n", "is a Boolean variable"),
    (SS, "[INPUT]\ndoor_open\nx:0...3\n[SYS_TRANS]\nx = door_open + 1\n",
     "is a Boolean variable"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx\n", "expected a comparison"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx = y\n", "not a declared variable"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx = )\n", "expected a number"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\n)\n", "expected a formula"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nx@1\n", "single bit"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\n$ 1 arm\n", "not a declared Boolean"),
    (SS, "[INPUT]\nx:-2...3\n", "negative lower bound"),
    (SS, "[INPUT]\nx:3...1\n", "empty range"),
    (SS, "[INPUT]\nx:0..3\n", "three dots"),
    (SS, "[INPUT]\n:0...3\n", "has no name"),
    (SS, "[INPUT]\nx:a:3\n", "too many"),
    (SS, "[INPUT]\nx@2\n", "must not contain `@`"),
    (SS, "[INPUT]\ndoor_open\ndoor_open\n", "declared twice"),
    (SS, "door_open\n[INPUT]\n", "before the first section"),
    (SS, "[OBSERVABLE_INPUT]\ndoor_open\n", "incomplete information"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\ndoor_open # why\n", "expected an operator"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\n(door_open & door_open\n", "expected `)`"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\nnext(door_open')\n", "primed inside next"),
    (SS, "[INPUT]\nx:0...3\n[SYS_TRANS]\nnext(x') = 1\n", "primed inside next"),
    (SS, "[INPUT]\ndoor_open\n[SYS_TRANS]\nnext(X door_open)\n", "inside another next"),
    (SS, "[INPUT]\ndoor_open\n[OUTPUT]\narm_moving\n[ENV_TRANS]\ndoor_open -> arm_moving'\n",
     "may not read next outputs"),
    # lang/spectra/parser.py and translate.py
    (SP, "module M\nweight w: 1 true;\n", "`weight`"),
    (SP, "module M\nsys boolean s;\ngar GE s;\n", "existential guarantee"),
    (SP, "module M\nsys boolean s;\ngar trig [s] |=> [s];\n", "`trig`"),
    (SP, "module M\nsys boolean s;\nregexp r := [s];\n", "`regexp`"),
    (SP, "module M\nsys boolean s;\ngar regexp([s]);\n", "`regexp(...)`"),
    (SP, "module M\ncounter c(0..3) { c = 0; inc: true; inc: false; }\n", "two `inc:`"),
    (SP, "module M\nsys boolean[2] a;\ngar a.all;\n", "aggregate `.all`"),
    (SP, "module M\ndefine d[2] := {true, false};\n", "array define"),
    (SP, "module M\nsys {1, 2} s;\n", "a number as an enumeration value"),
    (SP, "module M\nsys boolean s;\ngar forall i in boolean. s;\n", "a quantifier"),
    (SP, "module M\nsys boolean s;\nfoo bar;\n", "expected a declaration"),
    (SP, "module M\nsys 3 s;\n", "expected a type"),
    (SP, "sys boolean s;\n", "expected `module NAME`"),
    (SP, "import nope\nmodule M\n", "in double quotes"),
    (SP, "module M\nsys boolean s;\ngar s @ s;\n", "unexpected character"),
    (SP, "module M\nsys boolean s;\npattern P(a) { var boolean m; "
         "ini !m; alw next(m) = a; alwEv m; }\ngar P(s) & s;\n", "used inside a formula"),
    (SP, "module M\nenv boolean e;\nsys boolean s;\nasm alw next(s) -> e;\n",
     "may not read the next value of system variable `s`"),
    (SP, "module M\nsys boolean s;\ngar next(s);\n",
     "initial condition reads next values; add `G`"),
    (SP, "module M\nsys boolean s;\ngar s;\nasm Pred(s);\n", "not a predicate"),
]


@pytest.mark.parametrize("fmt, text, fragment", HEADLINE_CASES,
                         ids=[f"{c[0]}-{c[2]}" for c in HEADLINE_CASES])
def test_every_error_path_has_a_short_headline(fmt, text, fragment):
    from specc.compiler import compile_spec
    from specc.lang.formats import parse_as
    with pytest.raises(SpeccError) as info:
        compile_spec(parse_as(fmt, text, f"cell.{fmt}"))
    err = info.value
    shown = err.render()
    assert fragment in shown, shown  # the path meant, not another error on the way
    head = shown.split("\n")[0]
    assert head.startswith(f"cell.{fmt}:") and f"[{err.code}]: " in head, head
    assert len(head) < 120, head
    assert err.note is None or "\n" not in err.note  # at most one note line


def test_every_parser_state_names_what_it_expects_in_a_short_headline():
    """Whatever token the parser meets, in any state of its LALR table, the list of what
    it expected keeps the headline short: tokens are grouped (`an expression`, `an
    operator`, `a declaration, a property`) and cut after four."""
    from specc.lang.errors import Location, render
    from specc.lang.parser import _expected, _word, lark_parser
    lp = lark_parser()
    terminals = {t.name for t in lp.terminals} | {"$END"}
    table = lp.parser.parser.parser.parse_table  # lark's LALR table: state -> actions
    seen = set()
    for actions in table.states.values():
        words = {_word(t) for t in actions if t in terminals}
        if not words:
            continue
        message = f"unexpected 'arm_moving'; expected {_expected(words)}"
        seen.add(message)
        head = render(message, Location("cell.gr1", 999, 99), None, kind="syntax error",
                      code="E001")
        assert len(head) < 120, head
    assert len(seen) > 20  # the table was read: many different lists
    # a name as long as a user may write is cut in the headline (the caret shows it all)
    err = _error("env a : bool\nguarantee a " + "b" * 80 + "\n")
    assert _head(err) == ("bad.gr1:2:13: syntax error[E001]: unexpected 'bbbbbbbbbbbbb...'; "
                          "expected an operator or ':'")  # `a` may be a property's label


# ---- parser suggestions ------------------------------------------------------------------

SUGGESTIONS = [
    ("env button : bool\ngaurantee always button\n", 2, 1,
     "syntax error[E002]: `gaurantee` is not a keyword; did you mean `guarantee`?"),
    ("env button : bool\nsys m : bool\nguarantee alway button -> m\n", 3, 11,
     "syntax error[E002]: `alway` is not a keyword; did you mean `always`?"),
    ("enf button : bool\n", 1, 1,
     "syntax error[E002]: `enf` is not a keyword; did you mean `env`?"),
    ("env b : bool\nsys m : bool\nguarantee always b == m\n", 3, 20,
     "syntax error[E003]: `==` is not an operator of .gr1; write `=` for equality"),
    ("env b : bool\nsys m : bool\nguarantee always b && m\n", 3, 20,
     "syntax error[E003]: `&&` is not an operator of .gr1; write `&` for conjunction"),
    ("env b : bool\nsys m : bool\nguarantee always b || m\n", 3, 20,
     "syntax error[E003]: `||` is not an operator of .gr1; write `|` for disjunction"),
]


@pytest.mark.parametrize("text, line, column, head", SUGGESTIONS)
def test_parser_suggestions(text, line, column, head):
    err = _error(text)
    assert _head(err) == f"bad.gr1:{line}:{column}: {head}"
    caret = err.render().split("\n")[2]
    width = 2 if "E003" in head else len(head.split("`")[1])
    assert caret == "       | " + " " * (column - 1) + "^" * width


def test_no_suggestion_where_none_fits():
    err = _error("env a : bool\nguarantee a & & a\n")  # `& &`: two operators, not `&&`
    assert err.code == "E001" and err.message == "unexpected '&'; expected an expression"
    err = _error("env a : bool\nsys b : bool\nguarantee always a b\n")  # no keyword near `a`
    assert err.code == "E001" and err.message.startswith("unexpected 'b'")
    assert _error("sys x : 0..3\nguarantee x !== 1\n").code != "E003"


# ---- enumerations -------------------------------------------------------------------------

ROOMS = "env room : {A, B, C}\nsys moving : bool\n"


@pytest.mark.parametrize("prop, column", [
    ("guarantee always room = D -> moving", 25),
    ("guarantee always D != room' -> moving", 18),
    ("guarantee always room' in {A, D} -> moving", 31),
])
def test_an_enumeration_error_lists_the_values(prop, column):
    err = _error(ROOMS + prop)
    assert _head(err) == (f"bad.gr1:3:{column}: type error[E021]: `D` is not a value of "
                          "`room`; its values are A, B, C")


def test_a_value_of_another_enumeration_lists_the_values():
    err = _error("env c : {red, green}\nsys d : {up, down}\nguarantee c = up\n")
    assert _head(err) == ("bad.gr1:3:15: type error[E021]: `up` is not a value of `c`; its "
                          "values are red, green")


# ---- the HSR warnings, and errors as JSON -------------------------------------------------

def test_hsr_warnings_are_two_short_located_headlines(capsys):
    assert main(["check", str(HSR)]) == 0
    err = capsys.readouterr().err.replace(str(ROOT) + "/", "")
    heads = [line for line in err.split("\n") if "warning[" in line]
    assert heads[:2] == [
        "examples/hsr_delivery.gr1:140:1: warning[W001]: `tries_at_rest` leaves 2880 initial "
        "states no environment move",
        "examples/hsr_delivery.gr1:117:1: warning[W003]: the system wins only by leaving the "
        "environment without a legal move"]
    lines = err.split("\n")
    at = lines.index(heads[0])
    assert lines[at + 1] == "   140 | assume tries_at_rest: always RS != 0 -> tries = 0 & !S"
    # the example is the least blocked state in spec order, whatever the BDD order
    assert lines[at + 3].startswith("       = note: e.g. S=false, tries=1, RS=1: ")
    at = lines.index(heads[1])
    assert lines[at + 3] == ("       = note: assumptions reading outputs: `idle_waits`, "
                             "`tries_at_rest`; lost from O[2]=false, O[3]=false, BL=9, "
                             "CW=false, ...")


def test_check_explain_prints_the_code_s_text_under_the_warning(capsys):
    assert main(["check", str(HSR), "--explain"]) == 0
    err = capsys.readouterr().err
    assert "    " + CODES["W001"].text.split("\n")[0] in err
    assert "    " + CODES["W003"].text.split("\n")[0] in err


def test_json_warnings_and_errors_carry_codes(tmp_path, capsys):
    assert main(["check", str(HSR), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    by_code = {w["code"]: w for w in out["warnings"]}
    assert by_code["W001"]["line"] == 140 and by_code["W001"]["note"].startswith("e.g. ")
    assert by_code["W003"]["line"] == 117
    bad = tmp_path / "bad.gr1"
    bad.write_text(ROOMS + "guarantee always room = D -> moving\n", encoding="utf-8")
    assert main(["check", str(bad), "--json"]) == 2
    cap = capsys.readouterr()
    assert json.loads(cap.out)["error"] == {
        "kind": "type error", "code": "E021", "file": str(bad), "line": 3, "column": 25,
        "message": "`D` is not a value of `room`; its values are A, B, C"}
    assert cap.err.startswith(f"{bad}:3:25: type error[E021]: ")


# ---- specc explain ------------------------------------------------------------------------

def test_explain_a_known_code(capsys):
    assert main(["explain", "w001"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("W001: initial states where the environment cannot move\n\n")
    assert CODES["W001"].text in out


def test_explain_an_unknown_code_lists_the_known_ones(capsys):
    assert main(["explain", "X999"]) == 2
    cap = capsys.readouterr()
    head, note = cap.err.rstrip("\n").split("\n")
    assert head == ("usage error[E064]: unknown code 'X999'; `specc explain --list` lists every "
                    "code")
    assert note.startswith("       = note: known codes: E001-E015, E020-E029, ") and "W001-" in note
    assert cap.out == ""


def test_explain_list(capsys):
    assert main(["explain", "--list"]) == 0
    lines = capsys.readouterr().out.strip().split("\n")
    assert len(lines) == len(CODES) and lines[0].startswith("E001  syntax error")


# ---- the witness --------------------------------------------------------------------------

def _least_failing(sol: oracle.OracleSolution, robotics: bool) -> dict | None:
    """The least failing initial state in spec order, from the explicit oracle: inputs
    only (forall-exists), or inputs then outputs (forall-forall)."""
    vs = sol.variables
    env = [i for i, v in enumerate(vs) if v.owner == "env"]
    sys_ = [i for i, v in enumerate(vs) if v.owner == "sys"]
    rank = lambda i, x: vs[i].domain().index(x)  # noqa: E731 - the order of a value
    init = sol.env_init & sol.sys_init
    if robotics:
        bad = [s for s in init if s not in sol.winning]
        key = lambda s: [rank(i, s[i]) for i in env + sys_]  # noqa: E731
        pick = min(bad, key=key, default=None)
        return None if pick is None else {vs[i].name: pick[i] for i in env + sys_}
    ok = {tuple(s[i] for i in env) for s in init if s in sol.winning}
    bad = [s for s in sol.env_init if tuple(s[i] for i in env) not in ok]
    pick = min(bad, key=lambda s: [rank(i, s[i]) for i in env], default=None)
    return None if pick is None else {vs[i].name: pick[i] for i in env}


@settings(max_examples=150, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))
@given(specgen.specs(patterns=False, wide=True))
def test_witness_is_the_least_failing_initial_state(text):
    game = compile_text(text, "w.gr1")
    expected = oracle.solve_explicit(game.spec)
    for init, robotics in (("forall-exists", False), ("forall-forall", True)):
        full = solve(game, init=init, early_stop=False, keep_iterates=False)
        assert full.realizable == expected.realizable[init]
        if full.realizable:
            continue
        want = _least_failing(expected, robotics)
        assert full.witness == want, (text, init)
        # nor on the variable order: reverse it (CUDD) and ask again; nor on early stopping
        _reverse_order(game)
        again = solve(game, init=init, early_stop=False, keep_iterates=False)
        assert again.witness == want
        checked = solve(game, init=init, early_stop=True, keep_iterates=False)
        assert not checked.realizable
    # (measured: 120 of the 300 (spec, reading) pairs are unrealizable, both readings)


def _reverse_order(game) -> None:
    from dd import cudd
    m = game.bdd.bdd
    levels = {v: m.level_of_var(v) for v in m.vars}
    cudd.reorder(m, {v: len(levels) - 1 - lv for v, lv in levels.items()})


UNREAL = """\
env x : bool
env k : 0..2
sys y : bool
assume always k' = k
guarantee always y' = x
guarantee init y
guarantee always eventually !x & k = 1
"""


def test_check_and_synth_print_the_same_witness(tmp_path, capsys):
    spec = tmp_path / "u.gr1"
    spec.write_text(UNREAL, encoding="utf-8")
    assert main(["check", str(spec)]) == 1
    checked = [line for line in capsys.readouterr().out.split("\n") if line.startswith("witness")]
    assert main(["synth", str(spec), "--emit", "json", "-o", str(tmp_path / "o.json")]) == 1
    synthed = [line for line in capsys.readouterr().err.split("\n")
               if line.startswith("witness")]
    assert checked == synthed == ["witness   no winning initial output for the initial inputs "
                                  "x=false, k=0"]


def test_robotics_witness_labels_inputs_and_outputs(tmp_path, capsys):
    spec = tmp_path / "r.gr1"
    spec.write_text("env x : bool\nsys y : bool\nguarantee always !y -> !y'\n"
                    "guarantee always eventually y\n", encoding="utf-8")
    assert main(["check", str(spec), "--init", "robotics"]) == 1
    out = capsys.readouterr().out
    assert ("witness   the system loses from the initial inputs x=false and outputs y=false\n"
            in out)
    assert main(["check", str(spec), "--init", "robotics", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["witness"] == {"x": False, "y": False}



def test_a_long_source_line_is_shown_as_a_window_around_the_caret():
    """A generated file's line of 80,000 characters is cut to a window around the column,
    marked `...`, with the caret still under the offending text."""
    from specc.lang.errors import SHOWN, Location, render
    src = "a" * 5000 + "BAD" + "b" * 5000
    head, line, caret = render("m", Location("f.slugsin", 1, 5001, 1, 5004), src).split("\n")
    text = line.split(" | ", 1)[1]
    at = caret.index("^") - caret.index("|") - 2
    assert text.startswith("...") and text.endswith("...") and len(text) == SHOWN + 6
    assert text[at:at + 3] == "BAD" and caret.count("^") == 3
    # the end of a long line: no "..." after it, the caret on the last character
    _h, line, caret = render("m", Location("f", 1, 10003, 1, 10004), src).split("\n")
    text = line.split(" | ", 1)[1]
    assert not text.endswith("...") and text[caret.index("^") - caret.index("|") - 2] == "b"
