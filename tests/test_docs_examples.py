"""The examples of docs/language.md are real: every one is parsed and compiled.

Fenced blocks by info string:

- ```gr1        must parse and compile (`specc.lang.parse`, `specc.compiler.compile_spec`).
                Leading comment lines may say more:
                  `# warning: TEXT`   a warning containing TEXT must be reported (a block
                                      without such lines must report no warning);
                  `# -D NAME=VALUE`   compile with this constant override;
                  `# verdict: realizable|unrealizable`   also solve the game.
- ```gr1-error  must raise `specc.lang.SpeccError`; a first-line `# error: TEXT` says
                what the rendered message must contain.
- ```gr1-same   each line `LEFT == RIGHT` parses (as `guarantee LEFT`) to the same
                syntax tree as `guarantee RIGHT` (locations are not compared).
- ```lark       the grammar: must equal `specc.lang.grammar_text()` exactly.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from specc.compiler import compile_spec
from specc.lang import SpeccError, grammar_text, parse

DOC = Path(__file__).resolve().parents[1] / "docs" / "language.md"

_FENCE = re.compile(r"^```([A-Za-z0-9_-]*)[ \t]*\n(.*?)^```[ \t]*$", re.M | re.S)


def _blocks(kind: str) -> list[tuple[int, str]]:
    """(line number, text) of every fenced block of `kind` in the doc, in order."""
    text = DOC.read_text(encoding="utf-8")
    out = []
    for m in _FENCE.finditer(text):
        if m.group(1) == kind:
            out.append((text.count("\n", 0, m.start()) + 1, m.group(2)))
    return out


def _leading_comments(src: str) -> list[str]:
    """The comment lines at the top of a block, without the comment marker."""
    out = []
    for line in src.splitlines():
        s = line.strip()
        if s.startswith("#"):
            out.append(s[1:].strip())
        elif s.startswith("//"):
            out.append(s[2:].strip())
        elif s:
            break
    return out


def _directives(src: str, key: str) -> list[str]:
    return [c[len(key):].strip() for c in _leading_comments(src) if c.startswith(key)]


def _ids(blocks):
    return [f"line{line}" for line, _ in blocks]


GR1 = _blocks("gr1")
GR1_ERROR = _blocks("gr1-error")
GR1_SAME = _blocks("gr1-same")


def test_doc_has_examples():
    assert len(GR1) >= 20 and len(GR1_ERROR) >= 20 and GR1_SAME


@pytest.mark.parametrize("line,src", GR1, ids=_ids(GR1))
def test_gr1_example_compiles(line, src):
    file = f"docs/language.md (block at line {line})"
    defines = {}
    for d in _directives(src, "-D"):
        name, _, value = d.partition("=")
        defines[name.strip()] = int(value)
    try:
        game = compile_spec(parse(src, file), defines=defines)
    except SpeccError as e:
        pytest.fail(f"example at {file} does not compile:\n{e.render()}")
    got = [w.message for w in game.warnings]
    wanted = _directives(src, "warning:")
    for w in wanted:
        assert any(w in g for g in got), f"{file}: no warning containing {w!r}; got {got}"
    if not wanted:
        assert not got, f"{file}: unexpected warnings {got}"
    verdict = _directives(src, "verdict:")
    if verdict:
        from specc.synth import solve

        assert verdict[0] in ("realizable", "unrealizable")
        assert solve(game).realizable == (verdict[0] == "realizable"), file


@pytest.mark.parametrize("line,src", GR1_ERROR, ids=_ids(GR1_ERROR))
def test_gr1_error_example_is_rejected(line, src):
    file = f"docs/language.md (block at line {line})"
    with pytest.raises(SpeccError) as info:
        compile_spec(parse(src, file))
    wanted = _directives(src, "error:")
    if wanted:
        rendered = info.value.render()
        assert wanted[0] in rendered, f"{file}: expected {wanted[0]!r} in\n{rendered}"


def _same_lines():
    for line, src in GR1_SAME:
        for k, text in enumerate(src.splitlines()):
            if text.strip():
                yield pytest.param(text, id=f"line{line + 1 + k}")


@pytest.mark.parametrize("text", list(_same_lines()))
def test_gr1_same_parses_alike(text):
    left, sep, right = text.partition("==")
    assert sep, f"a gr1-same line needs `==`: {text!r}"
    a = parse("guarantee " + left.strip())
    b = parse("guarantee " + right.strip())
    assert a.items == b.items, f"{left.strip()!r} and {right.strip()!r} parse differently"


def test_grammar_block_matches_the_shipped_grammar():
    blocks = _blocks("lark")
    assert len(blocks) == 1, "docs/language.md must contain exactly one ```lark block"
    assert blocks[0][1] == grammar_text()
    assert grammar_text() == (Path(__file__).resolve().parents[1] / "lang" / "grammar.lark") \
        .read_text(encoding="utf-8")


def test_every_keyword_is_listed():
    """The reserved words of the doc are the keyword terminals of the grammar."""
    from specc.lang.parser import lark_parser

    words = {t.pattern.value for t in lark_parser().terminals
             if t.pattern.type == "str" and re.fullmatch(r"[A-Za-z_]\w*", t.pattern.value)}
    text = DOC.read_text(encoding="utf-8")
    section = text.split("**Reserved words.**", 1)[1].split("\n\n", 2)[1]
    listed = set(re.findall(r"`([A-Za-z_]\w*)`", section))
    assert listed == words
    assert f"These {len(words)} words" in text
