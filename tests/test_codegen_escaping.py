"""What a spec's names and file name can do to generated source: nothing.

Every emitter (Python, C, DOT, Slugs JSON) writes names it did not choose: the
spec's file name in the header stamp, variable and enumeration names in tables,
comments and string literals.  Each is quoted for its target (issue 15, item 8):

- the Python module imports without side effects, whatever the file name holds
  (triple quotes, newlines, backslashes, surrogates of undecodable bytes);
- the C compiles under `gcc -std=c99 -Wall -Wextra -Werror -pedantic` and its
  preprocessed text has nothing of the name outside comments and literals
  (`*/`, trigraphs such as `??/` and `??=`, newlines);
- the DOT parses (`dot -Tcanon`) and keeps the stamp on its comment line;
- the JSON parses and gives the name back.

And the C parts of item 12: a 5,000-character variable or enumeration name
stays `-pedantic` clean (C99 guarantees string literals of 4,095 characters
only), and a Boolean input byte a caller filled with 2 or 255 reads as true.
"""
from __future__ import annotations

import ast
import ctypes
import json
import shutil
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from specc.codegen import dot, generate
from specc.codegen.c import _comment, _cstr
from specc.codegen.cbinding import CController, compile_shared
from specc.codegen.dot import _text
from specc.codegen.python import _docstring
from specc.codegen.slugs_json import to_slugs_json
from specc.compiler import compile_text
from specc.lang import SpeccUsageError
from specc.lang.quoting import printable
from specc.synth import solve
from specc.synth.minimize import minimize
from specc.synth.strategy import explicit, extract

GCC = shutil.which("gcc")
DOT = shutil.which("dot")
needs_gcc = pytest.mark.skipif(GCC is None, reason="gcc is not installed")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]

SPEC = """
env r : bool
env m : {idle, busy}
sys g : bool
sys h : {on, off}
guarantee always (g <-> r & m = busy)
guarantee always eventually h = on
guarantee always eventually h = off
"""

# file names: the issue's injection, and every character class that can end a comment,
# a docstring or a string literal early, or that a compiler reads specially
HOSTILE_FILES = [
    'x"""\n__import__("os").system("touch PWNED")\n"""y.gr1',
    "x'''\n__import__('os').system('touch PWNED')\n'''y.gr1",
    'quote at the end"',
    'a*/ int pwned_by_comment = 1; /*b.gr1',
    'c\n#define pwned_by_newline 1\n.gr1',
    'trigraph ??/\n int pwned_by_trigraph; ??= ??( ??\' ".gr1',
    "cr\r int pwned_by_cr;\r.gr1",
    "pct %s %n %d {0} {} $x `id`.gr1",
    "uni \u00e9 \u65e5\u672c \u2028 \u0085 \x0c \x00 \x1b.gr1",
    "sur\udcff\udc80.gr1",
    "ends in a backslash \\",
]


def _strategy(text: str, name: str):
    game = compile_text(text, name)
    sol = solve(game, early_stop=False, keep_iterates=True)
    assert sol.realizable
    return game, extract(game, sol, seed=0)


@pytest.fixture(scope="module")
def hostile():
    """file name -> (game, strategy)."""
    return {name: _strategy(SPEC, name) for name in HOSTILE_FILES}


def _import_in_subprocess(source: str, where) -> subprocess.CompletedProcess:
    (where / "gen.py").write_bytes(source.encode("utf-8"))
    return subprocess.run([sys.executable, "-c", "import gen; print(gen.__doc__)"],
                          cwd=where, capture_output=True, text=True, timeout=60)


def _shown(name: str) -> str:
    """The file name as the stamp names it: its last path component."""
    return name.replace("\\", "/").rsplit("/", 1)[-1] or "<input>"


@pytest.mark.parametrize("form", ["explicit", "symbolic"])
def test_python_imports_without_side_effects(hostile, form, tmp_path):
    for k, name in enumerate(HOSTILE_FILES):
        _game, strategy = hostile[name]
        source = generate(strategy, "python", form=form).files[".py"]
        tree = ast.parse(source)  # one module: a docstring, then assignments and definitions
        assert isinstance(tree.body[0], ast.Expr)
        doc = ast.get_docstring(tree, clean=False)
        assert f"spec      {printable(_shown(name))}" in doc
        assert all(isinstance(s, (ast.Assign, ast.ImportFrom, ast.Import, ast.FunctionDef,
                                  ast.ClassDef)) for s in tree.body[1:]), name
        where = tmp_path / f"{form}{k}"
        where.mkdir()
        r = _import_in_subprocess(source, where)
        assert r.returncode == 0, (name, r.stderr)
        assert sorted(p.name for p in where.iterdir() if p.name != "__pycache__") == ["gen.py"]


def test_run_and_replay_run_no_code_of_the_file_name(tmp_path, monkeypatch, capsys):
    """The issue's reproducer: `specc run` and `specc replay` load the generated Python."""
    from specc.cli import main
    monkeypatch.chdir(tmp_path)
    name = HOSTILE_FILES[0]
    (tmp_path / name).write_text(SPEC)
    assert main(["run", name, "--plant", "random", "--steps", "3", "--trace", "t.jsonl"]) == 0
    assert main(["replay", "t.jsonl"]) == 0
    assert not (tmp_path / "PWNED").exists()
    assert "Traceback" not in capsys.readouterr().err


def _cc(files: dict, where, base: str) -> str:
    """Compile `files` (".h", ".c") with CFLAGS; the preprocessed source (comments gone)."""
    (where / f"{base}.h").write_text(files[".h"], encoding="utf-8")
    (where / f"{base}.c").write_text(files[".c"], encoding="utf-8")
    src = str(where / f"{base}.c")
    r = subprocess.run([GCC, *CFLAGS, "-c", src, "-o", str(where / f"{base}.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    pre = subprocess.run([GCC, "-std=c99", "-E", "-P", "-I", str(where), src],
                         capture_output=True, text=True)
    assert pre.returncode == 0, pre.stderr
    return pre.stdout


@needs_gcc
@pytest.mark.parametrize("form", ["explicit", "symbolic"])
def test_c_is_clean_whatever_the_file_name(hostile, form, tmp_path):
    for k, name in enumerate(HOSTILE_FILES):
        _game, strategy = hostile[name]
        g = generate(strategy, "c", form=form, base=f"ctl{k}")
        code = _cc(g.files, tmp_path, f"ctl{k}")
        assert "pwned" not in code, name  # nothing of the name left its comment
        for text in g.files.values():
            assert "??" not in text.replace("\\?", "")  # no trigraph anywhere


@pytest.mark.parametrize("name", HOSTILE_FILES)
def test_dot_and_json_keep_the_name_in_place(hostile, name):
    game, strategy = hostile[name]
    machine = explicit(strategy)
    for m in (machine, minimize(machine, hide_monitors=True)):
        source = dot.to_dot(m, game)
        lines = source.splitlines()
        assert lines[0].startswith("// ") and lines[1].startswith("digraph"), lines[:2]
        if DOT is not None:
            r = subprocess.run([DOT, "-Tcanon"], input=source.encode("utf-8"),
                               capture_output=True)
            assert r.returncode == 0 and r.stderr == b"", r.stderr
        doc = json.loads(to_slugs_json(m, game))
        assert doc["specc"]["spec"] == _shown(name)


@pytest.mark.parametrize("to", ["gr1", "slugsin", "structuredslugs"])
def test_convert_keeps_the_file_name_in_its_comment(tmp_path, to):
    """`specc convert` writes the file name in a header comment: a newline in it must not
    start spec text (`[SYS_TRANS]` / `false` would change the converted spec)."""
    from specc.cli import main

    def converted(name: str) -> list[str]:
        spec = tmp_path / name
        spec.write_text(SPEC)
        out = tmp_path / "out.txt"
        assert main(["convert", str(spec), "--to", to, "-o", str(out)]) == 0
        return [ln for ln in out.read_text(encoding="utf-8").splitlines()
                if not ln.startswith("#")]

    plain = converted("plain.gr1")
    for name in HOSTILE_FILES + ["q\n[SYS_TRANS]\nfalse\n.gr1", "q\nguarantee false\n.gr1"]:
        if "\x00" not in name and "/" not in name:  # (no file can be named so)
            assert converted(name) == plain, name


# ---- hostile identifiers: what the grammar allows -----------------------------------------
# Names that collide with the C API's own macros, enumeration constants and types once
# prefixed (CTRL_ERR_ASSUMPTION, CTRL_NUM_INPUTS, ctrl_status_t, the header guard), C
# keywords and standard types, and the names the generated Python uses itself.
IDENTS = """
env ERR : {ASSUMPTION, NULL, OK}
env int, inputs, code, v0 : bool
sys NUM : {INPUTS, OUTPUTS}
sys KIND : {BOOL, ENUM}
sys CONTROLLER : {H, Y}
sys status : {s1, s2}
sys state : {c, d}
sys return, main, uint8_t, self, Controller, _encode, SCHEMA : bool
sys a_b : 0..2
sys a : {b_MIN, b_MAX}
sys outputs : {e, f}
sys ctrl_reset, node, bits, unused, ready : bool
guarantee always (ctrl_reset <-> int)
guarantee always (outputs = e <-> ERR = OK)
guarantee always (NUM = INPUTS & KIND = BOOL & CONTROLLER = H & status = s1 & state = c)
guarantee always (a_b = 2 & a = b_MAX)
guarantee always !(return | main | uint8_t | self | Controller | _encode | SCHEMA)
guarantee always !(node | bits | unused | ready)
"""


def _forms(strategy):
    machine = explicit(strategy)
    return (("explicit", machine), ("minimized", minimize(machine, hide_monitors=True)),
            ("symbolic", None))


@needs_gcc
def test_hostile_identifiers(tmp_path):
    _game, strategy = _strategy(IDENTS, "controller.gr1")
    for variant, machine in _forms(strategy):
        form = "symbolic" if machine is None else "explicit"
        g = generate(strategy, "c", form=form, machine=machine, base="controller")
        _cc(g.files, tmp_path, "controller")
        py = generate(strategy, "python", form=form, machine=machine).files[".py"]
        ns: dict = {"__name__": "gen"}
        exec(compile(py, "<gen>", "exec"), ns)  # noqa: S102
        x = {"ERR": "OK", "int": False, "inputs": True, "code": True, "v0": False}
        out = ns["Controller"]().reset(x)
        assert (out["outputs"], out["ctrl_reset"], out["NUM"], out["a"]) == \
            ("e", False, "INPUTS", "b_MAX"), variant


def test_an_input_named_like_a_monitor_is_a_user_error(tmp_path, capsys):
    """`__` names are the compiler's monitors, which a controller computes: an input of
    the spec's own named so gets a clear error (it was an internal error, exit 3).  A
    monitor exported to Slugs and read back keeps its name, and still works."""
    from specc.cli import main
    text = "env __x : bool\nsys g : bool\nguarantee always (g <-> __x)\n"
    _game, strategy = _strategy(text, "u.gr1")
    for form in ("explicit", "symbolic"):
        with pytest.raises(SpeccUsageError, match="__x is named like specc's monitor"):
            generate(strategy, "python", form=form)
    spec = tmp_path / "u.gr1"
    spec.write_text(text)
    assert main(["synth", str(spec), "--emit", "python", "-o", str(tmp_path / "u.py")]) == 2
    assert "rename it" in capsys.readouterr().err


# ---- item 12: long names, Boolean input bytes ---------------------------------------------
LONG = "v" * 5000
LONG_VALUE = "e" * 5000
LONG_SPEC = f"""
env {LONG} : bool
env w : {{{LONG_VALUE}, f}}
sys g : bool
guarantee always (g <-> {LONG} & w = f)
"""


@needs_gcc
def test_names_over_4095_characters(tmp_path):
    _game, strategy = _strategy(LONG_SPEC, "long.gr1")
    for k, (variant, machine) in enumerate(_forms(strategy)):
        form = "symbolic" if machine is None else "explicit"
        g = generate(strategy, "c", form=form, machine=machine, prefix="ctrl", base=f"l{k}")
        _cc(g.files, tmp_path, f"l{k}")
        so = compile_shared(g.files, tmp_path / f"so{k}", base=f"l{k}")
        py = generate(strategy, "python", form=form, machine=machine).files[".py"]
        ns: dict = {"__name__": "gen"}
        exec(compile(py, "<gen>", "exec"), ns)  # noqa: S102
        c = CController(so, "ctrl", ns["SCHEMA"])
        for ctl in (c, ns["Controller"]()):
            assert ctl.reset({LONG: True, "w": "f"}) == {"g": True}
            assert ctl.step({LONG: True, "w": LONG_VALUE}) == {"g": False}
        # the schema tables hold the names in full (a char array, not a long literal)
        info = _VarInfo * 2
        ins = info.in_dll(c.lib, "ctrl_input_info")
        assert ins[0].name == LONG.encode() and ins[1].values[0] == LONG_VALUE.encode()


class _VarInfo(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("kind", ctypes.c_int), ("lo", ctypes.c_int32),
                ("hi", ctypes.c_int32), ("values", ctypes.POINTER(ctypes.c_char_p))]


BOOLS = """
env r : bool
env n : 0..2
sys g : bool
sys k : 0..2
guarantee always (g <-> r)
guarantee always (k = n)
"""


@needs_gcc
@pytest.mark.parametrize("byte", [2, 255])
def test_bool_input_bytes_other_than_0_and_1(tmp_path, byte):
    """A caller's struct may hold any byte in a Boolean field: it is a `uint8_t`, and any
    value but 0 is true (a `_Bool` holding 2 is undefined behaviour to read)."""
    _game, strategy = _strategy(BOOLS, "bools.gr1")
    for k, (variant, machine) in enumerate(_forms(strategy)):
        form = "symbolic" if machine is None else "explicit"
        g = generate(strategy, "c", form=form, machine=machine, prefix="ctrl", base=f"b{k}")
        so = compile_shared(g.files, tmp_path / f"so{k}", base=f"b{k}")
        schema = {"inputs": ({"name": "r", "type": "bool"},
                             {"name": "n", "type": "int", "lo": 0, "hi": 2}),
                  "outputs": ({"name": "g", "type": "bool"},
                              {"name": "k", "type": "int", "lo": 0, "hi": 2}),
                  "internal": ()}
        c = CController(so, "ctrl", schema)
        for fn in (c._reset, c._step, c._step):
            x, y = c.In(), c.Out()
            x.n = 1
            ctypes.memset(ctypes.addressof(x) + c.In.r.offset, byte, 1)  # whatever its type
            assert fn(c.state_buf, ctypes.byref(x), ctypes.byref(y)) == 0, (variant, byte)
            assert (y.g, y.k) == (True, 1), variant
        assert "    uint8_t r; /* r: bool" in g.files[".h"]
        assert c.In._fields_[0][1] is ctypes.c_uint8


def test_a_c_header_name_that_cannot_be_included_is_refused(tmp_path, capsys):
    from specc.cli import main
    spec = tmp_path / "s.gr1"
    spec.write_text(BOOLS)
    for bad in ('a"b', "a\\b", "a??=b"):
        assert main(["synth", str(spec), "--emit", "c", "-o", str(tmp_path / bad)]) == 2
        assert "cannot be named" in capsys.readouterr().err
    assert not [p.name for p in tmp_path.iterdir() if p.name != "s.gr1"]


# ---- the quoting helpers, on any text -----------------------------------------------------
_ANY = st.text(st.characters(codec=None, exclude_categories=()), max_size=40) | \
    st.text(st.sampled_from('"\'\\*/?=#\n\r\t\x00\x85\u2028\udcff%{}<>'), max_size=40)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(_ANY)
def test_quoting_helpers_on_any_text(text):
    shown = printable(text)
    assert shown.isprintable() and len(shown.splitlines()) <= 1
    assert ast.literal_eval(_docstring(text)) == text
    comment = _comment(text)
    assert "*/" not in comment and "/*" not in comment and "??" not in comment
    assert comment.isprintable()
    lit = _cstr(text)
    body = lit[1:-1].replace("\\\\", "").replace('\\"', "").replace("\\?", "")
    assert '"' not in body and "?" not in body and lit.isascii() and lit.isprintable()
    label = _text(text)
    assert '"' not in label.replace("\\\\", "").replace('\\"', "")
