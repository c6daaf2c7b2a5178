"""Parsing `.gr1` text into the AST of `specc.lang.ast` (Lark, LALR(1)).

The grammar lives in `grammar.lark` beside this module.  Lark errors are turned
into `SpeccSyntaxError`s that name the file, line and column, show the line
with a caret and list what was expected in the words a user writes; a
misspelt keyword gets the nearest one (`gaurantee`: did you mean `guarantee`?)
and C's `==`, `&&`, `||` the operators the language writes (`=`, `&`, `|`).  Errors
raised inside the transformer reach the caller unwrapped (lark wraps them in
`VisitError`; `parse` unwraps them in one place).
"""
from __future__ import annotations

import difflib
from functools import lru_cache
from importlib import resources

import sys

# lark imports the `regex` module whenever it is installed, though it uses it only for
# a parser built with `regex=True` (ours is not): about 10 ms of `specc check`'s start-up
# (issue 13).  It is hidden while lark loads, and only if nothing has loaded it already.
_REGEX_HIDDEN = "regex" not in sys.modules
if _REGEX_HIDDEN:
    sys.modules["regex"] = None  # type: ignore[assignment]  # `import regex` fails
try:
    from lark import Lark, Token, Transformer, Tree, v_args
    from lark.exceptions import (UnexpectedCharacters, UnexpectedEOF, UnexpectedInput,
                                 UnexpectedToken, VisitError)
finally:
    if _REGEX_HIDDEN:
        del sys.modules["regex"]

from . import ast as A
from .errors import Location, SpeccError, SpeccSyntaxError
from .numbers import int_literal

__all__ = ["parse", "grammar_text", "lark_parser", "keywords"]

# How lark's terminal names read to a user.
_TERMINAL_WORDS = {
    "NAME": "a name", "INT": "a number", "LPAR": "'('", "RPAR": "')'",
    "LSQB": "'['", "RSQB": "']'", "LBRACE": "'{'", "RBRACE": "'}'",
    "COLON": "':'", "COMMA": "','", "DOT": "'.'", "QUOTE": "\"'\"", "EQUAL": "'='",
    "BANG": "'!'", "VBAR": "'|'", "AMPERSAND": "'&'", "MINUS": "'-'",
"ENV": "'env'", "SYS": "'sys'",
    "ASSUME": "'assume'", "GUARANTEE": "'guarantee'", "INIT": "'init'",
    "FORALL": "'forall'", "EXISTS": "'exists'", "G": "'G'", "F": "'F'", "X": "'X'",
    "U": "'U'", "W": "'W'", "$END": "end of input",
}


def grammar_text() -> str:
    """The Lark grammar of the language, as shipped."""
    return resources.files(__package__).joinpath("grammar.lark").read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The LALR parser of `grammar.lark`, built once per process and, across
    processes, loaded from Lark's cache (`_cache_file`): analysing the grammar
    takes 0.15 s, loading the cached tables 0.01 s."""
    text = grammar_text()
    return Lark(text, parser="lalr", lexer="basic", propagate_positions=True,
                cache=_cache_file(text), maybe_placeholders=False)


def _cache_file(text: str) -> str | bool:
    """Where Lark keeps the analysed parser: a file in the user's own cache
    directory (`$XDG_CACHE_HOME/specc` or `~/.cache/specc`, mode 0700), named by
    the grammar's hash and Lark's and Python's versions.  Not Lark's `cache=True`,
    a predictable name in the shared temporary directory: the file is a pickle,
    and loading one that another user planted there would run their code.  Lark
    checks the hash stored inside and rebuilds a stale or unreadable file (and
    carries on when it cannot write one).  False (no cache: each process analyses
    the grammar) when the directory cannot be made or is not the user's."""
    import hashlib
    import os
    import sys

    import lark
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "specc")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        owner = os.stat(folder).st_uid
    except OSError:
        return False
    if hasattr(os, "getuid") and owner != os.getuid():  # someone else's folder: no pickle
        return False
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
    return os.path.join(folder, f"parser-{digest}-lark{lark.__version__}-"
                        f"py{sys.version_info[0]}{sys.version_info[1]}.pickle")


def _word(term: str) -> str:
    if term in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[term]
    try:
        pattern = lark_parser().get_terminal(term).pattern
        if pattern.type == "str":
            return f"'{pattern.value}'"
    except KeyError:
        pass
    return term.lower()


class _Build(Transformer):
    """Lark tree -> frozen AST dataclasses, positions kept."""

    def __init__(self, file: str):
        super().__init__()
        self.file = file

    def _loc(self, meta) -> Location:
        if getattr(meta, "empty", True):
            return Location(self.file)
        return Location(self.file, meta.line, meta.column, meta.end_line, meta.end_column)

    # ---- items
    @v_args(meta=True)
    def start(self, meta, items):
        return tuple(items)

    @v_args(meta=True)
    def const_decl(self, meta, c):
        return A.ConstDecl(str(c[0]), c[1], self._loc(meta))

    @v_args(meta=True)
    def var_decl(self, meta, c):
        owner = c[0]
        names = tuple(str(x) for x in c[1:] if isinstance(x, Token) and x.type == "NAME")
        dims = tuple(x for x in c if isinstance(x, A.Dim))
        vtype = c[-1]
        return A.VarDecl(owner, names, dims, vtype, self._loc(meta))

    @v_args(meta=True)
    def dim(self, meta, c):
        return A.Dim(c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def t_bool(self, meta, c):
        return A.TBool(self._loc(meta))

    @v_args(meta=True)
    def t_range(self, meta, c):
        return A.TRange(c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def t_enum(self, meta, c):
        return A.TEnum(tuple(str(x) for x in c), self._loc(meta))

    def owner(self, c):
        return str(c[0])

    def kind(self, c):
        return str(c[0])

    def cmp_op(self, c):
        return str(c[0])

    add_op = mul_op = cmp_op

    @v_args(meta=True)
    def define_decl(self, meta, c):
        params = c[1] if len(c) == 3 else ()
        return A.DefineDecl(str(c[0]), params, c[-1], self._loc(meta))

    def params(self, c):
        return tuple(str(x) for x in c)

    def label(self, c):
        return str(c[0])

    @v_args(meta=True)
    def prop(self, meta, c):
        kind = c[0]
        name = None
        init = False
        for x in c[1:-1]:
            if isinstance(x, Token) and x.type == "INIT":
                init = True
            else:
                name = x
        return A.Prop(kind, name, init, c[-1], self._loc(meta))

    @v_args(meta=True)
    def block(self, meta, c):
        return A.Block(str(c[1]), c[2], c[3], tuple(c[4:]), self._loc(meta))

    @v_args(meta=True)
    def ts_decl(self, meta, c):
        return A.TSDecl(c[0], str(c[1]), c[2], tuple(c[3:]), self._loc(meta))

    @v_args(meta=True)
    def ts_init(self, meta, c):
        return A.TSInit(tuple(c[1:]), self._loc(meta))

    @v_args(meta=True)
    def ts_edge(self, meta, c):
        label = None
        guard = action = None
        exprs = []
        for x in c:
            if isinstance(x, str) and not isinstance(x, Token):
                label = x
            elif isinstance(x, tuple) and x and x[0] == "when":
                guard = x[1]
            elif isinstance(x, tuple) and x and x[0] == "do":
                action = x[1]
            else:
                exprs.append(x)
        return A.TSEdge(label, exprs[0], tuple(exprs[1:]), guard, action, self._loc(meta))

    def ts_guard(self, c):
        return ("when", c[0])

    def ts_action(self, c):
        return ("do", c[0])

    @v_args(meta=True)
    def ts_block(self, meta, c):
        return A.TSBlock(str(c[1]), c[2], c[3], tuple(c[4:]), self._loc(meta))

    # ---- expressions
    @v_args(meta=True)
    def iff(self, meta, c):
        return A.Binary("<->", c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def implies(self, meta, c):
        return A.Binary("->", c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def or_(self, meta, c):
        return self._chain("|", meta, c)

    @v_args(meta=True)
    def xor(self, meta, c):
        return A.Binary("xor", c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def and_(self, meta, c):
        return self._chain("&", meta, c)

    def _chain(self, op: str, meta, c):
        """`a op b op c ...`, flattened by `_flatten_and_check` into one node: rebuilt
        here, in a loop, as the left-associated AST the grammar defines."""
        if not isinstance(c[0], _Spine):  # pragma: no cover - every chain is flattened
            return A.Binary(op, c[0], c[1], self._loc(meta))
        e = c[1]
        for m, right in zip(c[0].metas, c[2:]):
            e = A.Binary(op, e, right, self._loc(m))
        return e

    @v_args(meta=True)
    def tbinary(self, meta, c):
        return A.TemporalBinary(str(c[1]), c[0], c[2], self._loc(meta))

    @v_args(meta=True)
    def not_(self, meta, c):
        return A.Unary("!", c[0], self._loc(meta))

    @v_args(meta=True)
    def tunary(self, meta, c):
        return A.Temporal(str(c[0]), c[1], self._loc(meta))

    @v_args(meta=True)
    def always(self, meta, c):
        return A.Temporal("G", c[0], self._loc(meta))

    @v_args(meta=True)
    def eventually(self, meta, c):
        return A.Temporal("F", c[0], self._loc(meta))

    @v_args(meta=True)
    def quant(self, meta, c):
        return A.Quant(str(c[0]), str(c[1]), c[2], c[3], c[4], self._loc(meta))

    @v_args(meta=True)
    def compare(self, meta, c):
        return A.Binary(str(c[1]), c[0], c[2], self._loc(meta))

    @v_args(meta=True)
    def in_range(self, meta, c):
        return A.InRange(c[0], c[1], c[2], self._loc(meta))

    @v_args(meta=True)
    def in_set(self, meta, c):
        return A.InSet(c[0], tuple(c[1:]), self._loc(meta))

    @v_args(meta=True)
    def arith(self, meta, c):
        return A.Binary(str(c[1]), c[0], c[2], self._loc(meta))

    @v_args(meta=True)
    def neg(self, meta, c):
        return A.Unary("-", c[0], self._loc(meta))

    @v_args(meta=True)
    def prime(self, meta, c):
        return A.Next(c[0], self._loc(meta))

    @v_args(meta=True)
    def num(self, meta, c):
        return A.Num(int_literal(str(c[0]), self._loc(meta)), self._loc(meta))

    @v_args(meta=True)
    def true(self, meta, c):
        return A.BoolLit(True, self._loc(meta))

    @v_args(meta=True)
    def false(self, meta, c):
        return A.BoolLit(False, self._loc(meta))

    @v_args(meta=True)
    def name(self, meta, c):
        return A.Name(str(c[0]), self._loc(meta))

    @v_args(meta=True)
    def member(self, meta, c):
        return A.Member(str(c[0]), str(c[1]), self._loc(meta))

    @v_args(meta=True)
    def index(self, meta, c):
        return A.Index(c[0], c[1], self._loc(meta))

    @v_args(meta=True)
    def call(self, meta, c):
        return A.Call(str(c[0]), tuple(c[1:]), self._loc(meta))

    @v_args(meta=True)
    def next_(self, meta, c):
        return A.Next(c[0], self._loc(meta))


def _end_of_input(text: str) -> tuple[int, int]:
    """Where the input ended too early: just after its last token (not after trailing
    comments or blank lines), lines counted at "\n" as lark counts them."""
    last = None
    try:
        for last in lark_parser().lex(text):
            pass
    except UnexpectedInput:  # pragma: no cover - the parser lexed it all already
        last = None
    if last is not None and last.end_line and last.end_column is not None:
        return last.end_line, last.end_column
    lines = text.split("\n")
    return len(lines), len(lines[-1]) + 1


def _syntax_error(e: UnexpectedInput, text: str, file: str) -> SpeccSyntaxError:
    line, col = getattr(e, "line", 0) or 0, getattr(e, "column", 0) or 0
    if isinstance(e, UnexpectedEOF) or (isinstance(e, UnexpectedToken) and e.token.type == "$END"):
        line, col = _end_of_input(text)
        msg = "unexpected end of input; expected " + _expected({_word(t) for t in e.expected})
        return SpeccSyntaxError(msg, Location(file, line, col), source=text, code="E005")
    if isinstance(e, UnexpectedToken):
        tok = e.token
        hint = _foreign_operator(tok, text, file) or _misspelt(tok, e, text, file)
        if hint is not None:
            return hint
        expected = _expected({_word(t) for t in e.accepts or e.expected})
        msg = f"unexpected {_shown(str(tok.value))}; expected {expected}"
        return SpeccSyntaxError(msg, _token_loc(tok, file), source=text, code="E001")
    if isinstance(e, UnexpectedCharacters):
        pos = e.pos_in_stream
        ch = text[pos] if pos is not None and 0 <= pos < len(text) else "?"
        allowed = _expected({_word(t) for t in (e.allowed or ())}) if e.allowed else ""
        msg = f"unexpected character {ch!r}"
        if allowed and not allowed.endswith("..."):  # the lexer allows most tokens: a long
            msg += "; expected " + allowed           # list would say nothing
        note = _CHARACTER_NOTES.get(ch)
        return SpeccSyntaxError(msg, Location(file, line, col, line, col + 1), source=text,
                                code="E004", note=note)
    return SpeccSyntaxError(str(e), Location(file, line, col), source=text)


def _token_loc(tok: Token, file: str) -> Location:
    return Location(file, tok.line or 0, tok.column or 0, tok.end_line or tok.line or 0,
                    tok.end_column or (tok.column or 0) + len(str(tok.value)))


# `==`, `&&`, `||` of C-like languages, and what .gr1 writes instead (docs/language.md, 5.1)
_FOREIGN = {"=": "=", "&": "&", "|": "|"}


def _foreign_operator(tok: Token, text: str, file: str) -> SpeccSyntaxError | None:
    """`a == b`, `a && b`, `a || b`: the lexer reads two one-character operators, and the
    parser stops at the second; say which operator the language writes instead."""
    value, pos = str(tok.value), tok.start_pos
    if value not in _FOREIGN or pos is None or pos < 1 or text[pos - 1] != value:
        return None
    if value == "=" and pos >= 2 and text[pos - 2] in "!<>=":  # `!==`, `<==`: not C's `==`
        return None
    meaning = {"=": "equality", "&": "conjunction", "|": "disjunction"}[value]
    line, col = tok.line or 0, tok.column or 1
    loc = Location(file, line, col - 1, line, col + 1)  # both characters
    return SpeccSyntaxError(f"`{value * 2}` is not an operator of .gr1; write `{_FOREIGN[value]}` "
                            f"for {meaning}", loc, source=text, code="E003")


@lru_cache(maxsize=1)
def keywords() -> tuple[str, ...]:
    """The grammar's keywords (every terminal that is a literal word), sorted."""
    words = {t.pattern.value for t in lark_parser().terminals
             if t.pattern.type == "str" and t.pattern.value.isalpha()}
    return tuple(sorted(words))


def _literal(term: str) -> str | None:
    """The word of a terminal that is a keyword, or None."""
    try:
        pattern = lark_parser().get_terminal(term).pattern
    except KeyError:
        return None
    return pattern.value if pattern.type == "str" and pattern.value.isalpha() else None


def _misspelt(tok: Token, e: UnexpectedToken, text: str, file: str) -> SpeccSyntaxError | None:
    """A name where a keyword is expected and close to one (`gaurantee`), or a name just
    before the unexpected token that is close to a keyword (`alway button`: `alway` was
    read as a name, the parser stops at `button`).  Suggests the nearest keyword
    (difflib's ratio; one-letter keywords such as `G` are never suggested)."""
    if tok.type == "NAME":
        expected = sorted({w for t in (e.accepts or e.expected) if (w := _literal(t))
                           and len(w) > 1})
        close = difflib.get_close_matches(str(tok.value), expected, n=1, cutoff=0.6)
        if close:
            return _did_you_mean(tok, close[0], text, file)
    prev = _previous_token(text, tok.start_pos)
    if prev is not None and prev.type == "NAME":
        close = difflib.get_close_matches(str(prev.value), [k for k in keywords() if len(k) > 2],
                                          n=1, cutoff=0.8)
        if close:
            return _did_you_mean(prev, close[0], text, file)
    return None


def _did_you_mean(tok: Token, keyword: str, text: str, file: str) -> SpeccSyntaxError:
    return SpeccSyntaxError(f"`{tok.value}` is not a keyword; did you mean `{keyword}`?",
                            _token_loc(tok, file), source=text, code="E002")


def _previous_token(text: str, pos: int | None) -> Token | None:
    """The token that ends before offset `pos` (lexed again: errors only)."""
    if pos is None:
        return None
    last = None
    try:
        for t in lark_parser().lex(text):
            if t.start_pos is None or t.start_pos >= pos:
                break
            last = t
    except UnexpectedInput:
        pass
    return last


# Groups of expected tokens that read as one phrase: an LALR parser expects up to 30
# tokens after an expression, and a headline stays under 120 characters (issue 12).
# A group is named when enough of its members are expected; its members then go.
_ITEM = ("'assume'", "'const'", "'define'", "'env'", "'forall'", "'guarantee'", "'sys'")
_ITEM_WORDS = "a declaration, a property"  # one entry of the list; see _expected
_START = ("a name", "a number", "'('", "'!'", "'-'", "'true'", "'false'", "'next'", "'G'",
          "'F'", "'X'", "'always'", "'eventually'", "'exists'", "'forall'")
_OPERATOR = ("'&'", "'|'", "'->'", "'<->'", "'xor'", "'='", "'!='", "'<'", "'<='", "'>'",
             "'>='", "'+'", "'-'", "'*'", "'/'", "'%'", "'U'", "'W'", "'in'",
             "\"'\"", "'('", "'['", "'.'")  # postfix: prime, call, index, member
_MAX_SHOWN = 4  # entries of the list; more are cut to three and "..."

# characters that other spec languages write, and what .gr1 does instead
_CHARACTER_NOTES = {
    ";": "`.gr1` needs no `;`: an item ends where the next one begins",
}


def _expected(words: set[str]) -> str:
    """What the parser expected, in a few words: groups named (`an expression`, `an
    operator`, `a declaration, a property`), then single tokens, cut after four."""
    left = set(words)
    named = []
    if "'bool'" in left and "a name" in left:  # a variable's type
        named.append("a type (`bool`, `lo..hi`, `{A, B}`)")
        left -= {"'bool'", "'{'", *_START}
    if "a name" in left and sum(w in left for w in _START) >= 4:
        named.append("an expression")
        left -= set(_START)
    if sum(w in left for w in _OPERATOR) >= 4:
        named.append("an operator")
        left -= set(_OPERATOR)
    if sum(w in left for w in _ITEM) >= 4:
        # a file may end after any item: that goes unsaid; and after an expression (where
        # an operator may follow) a new item is not worth the words: the token that was
        # met cannot start one, or it would not be an error
        if "an operator" not in named:
            named.append(_ITEM_WORDS)
        left -= {*_ITEM, "end of input"}
    # word classes first, then closing brackets (at the end of input, an unclosed one is
    # the likely slip), the end of input last
    rest = sorted(left, key=lambda w: (w == "end of input", not w.startswith("a "),
                                       w not in ("')'", "']'", "'}'"), w))
    shown = named + rest
    if len(shown) > _MAX_SHOWN:
        shown = shown[:_MAX_SHOWN - 1] + ["..."]
    if not shown:  # pragma: no cover - lark names at least one token
        return "another token"
    if len(shown) == 1:
        return "a declaration or a property" if shown[0] == _ITEM_WORDS else shown[0]
    last = shown[-1]
    if last == _ITEM_WORDS:  # "an operator, a declaration or a property"
        return ", ".join(shown[:-1] + ["a declaration"]) + " or a property"
    return ", ".join(shown[:-1]) + " or " + last


def _shown(token: str) -> str:
    """A token as the headline quotes it: a long name is cut (the caret shows it all)."""
    return repr(token if len(token) <= 16 else token[:13] + "...")


# Deeper nesting is refused with a located error: the transformer and the compiler
# passes recurse over the tree and would overflow Python's stack (real specs nest
# about 10 levels).  A chain of one associative operator, `a & b & ...` or
# `a | b | ...`, does not nest: it counts as one level whatever its length
# (`_flatten_and_check`), and the compiler takes its operands in a loop.
MAX_NESTING = 200

# the rules whose left-recursive chains are flattened (grammar.lark: disj, conj)
_CHAINS = ("and_", "or_")


class _Spine:
    """The first child of a flattened chain: the positions of its binary nodes,
    innermost (`a op b`) first, so that each rebuilt node keeps its own span."""

    __slots__ = ("metas",)

    def __init__(self, metas: list):
        self.metas = metas


def _too_deep(loc: Location, text: str) -> SpeccSyntaxError:
    return SpeccSyntaxError(f"this expression nests more than {MAX_NESTING} levels; split it into "
                            "several properties", loc, source=text, code="E006",
                            note="or write `forall i in 1..N: ...` instead of a long expansion")


def _flatten_and_check(tree: Tree, text: str, file: str) -> None:
    """Refuse nesting deeper than MAX_NESTING; flatten each chain of `&` (or of `|`)
    into one node `[_Spine, operand, operand, ...]`, in place.

    LALR builds `a & b & c` as `and_(and_(a, b), c)`: a left spine as deep as the
    chain is long.  Iterative (the check itself must not recurse), leftmost node
    first, so the error points at the first place that is too deep."""
    stack = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING:
            m = node.meta
            loc = (Location(file) if getattr(m, "empty", True)
                   else Location(file, m.line, m.column, m.end_line, m.end_column))
            raise _too_deep(loc, text)
        if node.data in _CHAINS and not isinstance(node.children[0], _Spine):
            spine = [node]
            while isinstance(spine[-1].children[0], Tree) and \
                    spine[-1].children[0].data == node.data:
                spine.append(spine[-1].children[0])
            spine.reverse()  # innermost first
            node.children = [_Spine([s.meta for s in spine]), spine[0].children[0],
                             *(s.children[1] for s in spine)]
        stack.extend((c, depth + 1) for c in reversed(node.children) if isinstance(c, Tree))


def parse(text: str, file: str = "<input>") -> A.Spec:
    """Parse `.gr1` source text; raise `SpeccSyntaxError` with a location on bad input."""
    if not isinstance(text, str):
        raise TypeError("parse() takes the source text as a str")
    try:
        tree = lark_parser().parse(text)
    except UnexpectedInput as e:
        raise _syntax_error(e, text, file) from None
    _flatten_and_check(tree, text, file)
    try:
        items = _Build(file).transform(tree)
    except VisitError as e:  # lark wraps what the transformer raises
        inner = e.orig_exc
        if isinstance(inner, SpeccError):
            raise inner.with_source(text) from None
        if isinstance(inner, RecursionError):  # the caller's stack was already deep
            raise _too_deep(Location(file, 1, 1), text) from None
        raise
    except RecursionError:
        raise _too_deep(Location(file, 1, 1), text) from None
    return A.Spec(tuple(items), file=file, source=text)
