"""Hypothesis strategies for small random `.gr1` specs (for the differential oracle).

`specs()` draws the text of a type-correct spec with 1-2 environment and 1-2
system variables (mostly `bool`, sometimes a small integer range or a
three-valued enumeration), and 0-2 assumptions and guarantees of each kind:
`init`, `always` (safety) and `always eventually` (justice), plus now and then
one LTL pattern (`eventually p`, `always (p -> eventually q)`, `p U q`,
`p W q`) that the compiler translates with a monitor variable.

Formulas are built from the variables the part may read (the type rules of
`docs/design.md`):

    env init      current env variables
    sys init      current env and sys variables
    env safety    current env and sys, next env (never next sys)
    sys safety    current and next of everything
    justice       current and next of everything (evaluated on a step)

with `! & | -> <-> xor`, `x'` and `next(x)`, `next(...)`/`X (...)` of a
current-state formula, comparisons `= != < <= > >=` between integer terms
(`n`, `n'`, `n + 1`, `n - 1`, `2 * n`, `n + m`, constants just outside the
range too), `in lo..hi`, and enumeration values.  Every binary operator is
parenthesised, so the text does not depend on precedence.  State spaces stay
tiny (at most 36 states before monitors) so that an explicit solver is fast.
"""
from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

__all__ = ["Var", "ENUM_VALUES", "variables", "formula", "specs", "render"]

ENUM_VALUES = ("red", "green", "blue")
INT_RANGES = ((0, 2), (1, 3), (1, 2), (0, 1))
BOOL_OPS = ("&", "|", "->", "<->", "xor")
CMP_OPS = ("=", "!=", "<", "<=", ">", ">=")


@dataclass(frozen=True)
class Var:
    name: str
    owner: str  # "env" or "sys"
    kind: str  # "bool", "int", "enum"
    lo: int = 0
    hi: int = 1

    @property
    def size(self) -> int:
        return 2 if self.kind == "bool" else len(ENUM_VALUES) if self.kind == "enum" \
            else self.hi - self.lo + 1

    def decl(self) -> str:
        typ = {"bool": "bool", "enum": "{" + ", ".join(ENUM_VALUES) + "}"}.get(
            self.kind, f"{self.lo}..{self.hi}")
        return f"{self.owner} {self.name}: {typ}"


@st.composite
def _var(draw, name: str, owner: str, scalar: bool) -> Var:
    kind = "bool" if scalar else draw(st.sampled_from(["bool", "bool", "int", "int", "enum"]))
    if kind == "int":
        lo, hi = draw(st.sampled_from(INT_RANGES))
        return Var(name, owner, "int", lo, hi)
    return Var(name, owner, kind)


@st.composite
def variables(draw, *, wide: bool = False) -> tuple[Var, ...]:
    """1-2 env and 1-2 sys variables, at most one non-Boolean per side (any: `wide`)."""
    out: list[Var] = []
    for owner, prefix in (("env", "x"), ("sys", "y")):
        n = draw(st.integers(1, 2))
        pick = draw(st.integers(-1, n - 1))  # which one may be non-Boolean (-1: none)
        for k in range(n):
            out.append(draw(_var(f"{prefix}{k}", owner, scalar=not wide and k != pick)))
    return tuple(out)


# ---- formulas ---------------------------------------------------------------------

def _ref(draw, v: Var, nxt: bool) -> str:
    if not nxt:
        return v.name
    return draw(st.sampled_from([f"{v.name}'", f"{v.name}'", f"next({v.name})"]))


def _int_term(draw, refs: list[tuple[Var, bool]]) -> str:
    v, nxt = draw(st.sampled_from(refs))
    r = _ref(draw, v, nxt)
    shape = draw(st.integers(0, 5))
    if shape == 0:
        return f"({r} + 1)"
    if shape == 1:
        return f"({r} - 1)"
    if shape == 2:
        return f"(2 * {r})"
    if shape == 3 and len(refs) > 1:
        w, wn = draw(st.sampled_from(refs))
        return f"({r} + {_ref(draw, w, wn)})"
    return r


@st.composite
def _atom(draw, refs: tuple[tuple[Var, bool], ...]) -> str:
    bools = [(v, n) for v, n in refs if v.kind == "bool"]
    ints = [(v, n) for v, n in refs if v.kind == "int"]
    enums = [(v, n) for v, n in refs if v.kind == "enum"]
    kinds = ["bool"] * 4 * bool(bools) + ["int"] * 3 * bool(ints) + ["enum"] * 2 * bool(enums)
    kind = draw(st.sampled_from(kinds))
    if draw(st.integers(0, 15)) == 0:
        return draw(st.sampled_from(["true", "false"]))
    if kind == "bool":
        v, n = draw(st.sampled_from(bools))
        r = _ref(draw, v, n)
        others = [(w, wn) for w, wn in bools if (w, wn) != (v, n)]
        if others and draw(st.integers(0, 4)) == 0:  # Booleans compared with = / !=
            w, wn = draw(st.sampled_from(others))
            return f"({r} {draw(st.sampled_from(['=', '!=']))} {_ref(draw, w, wn)})"
        return r
    if kind == "int":
        left = _int_term(draw, ints)
        shape = draw(st.integers(0, 4))
        if shape == 0:
            v, _ = draw(st.sampled_from(ints))
            lo = draw(st.integers(v.lo, v.hi))
            hi = draw(st.integers(lo, v.hi))
            return f"({left} in {lo}..{hi})"
        op = draw(st.sampled_from(CMP_OPS))
        if shape <= 2:
            v, _ = draw(st.sampled_from(ints))
            return f"({left} {op} {draw(st.integers(v.lo - 1, v.hi + 1))})"
        return f"({left} {op} {_int_term(draw, ints)})"
    v, n = draw(st.sampled_from(enums))
    op = draw(st.sampled_from(["=", "!="]))
    others = [(w, wn) for w, wn in enums if (w, wn) != (v, n)]
    if others and draw(st.booleans()):
        w, wn = draw(st.sampled_from(others))
        return f"({_ref(draw, v, n)} {op} {_ref(draw, w, wn)})"
    return f"({_ref(draw, v, n)} {op} {draw(st.sampled_from(ENUM_VALUES))})"


@st.composite
def formula(draw, refs: tuple[tuple[Var, bool], ...], depth: int = 2) -> str:
    """A Boolean formula reading only the (variable, is_next) pairs in `refs`."""
    choice = draw(st.integers(0, 9)) if depth > 0 else 0
    if choice <= 3:
        return draw(_atom(refs))
    if choice == 4:
        return f"!({draw(formula(refs, depth - 1))})"
    if choice == 5:
        # next(...) / X (...) of a current-state formula over variables whose next is readable
        ahead = tuple((v, False) for v, n in refs if n)
        if ahead:
            op = draw(st.sampled_from(["next", "X "]))
            return f"{op}({draw(formula(ahead, depth - 1))})"
    op = draw(st.sampled_from(BOOL_OPS))
    return f"({draw(formula(refs, depth - 1))} {op} {draw(formula(refs, depth - 1))})"


def _refs(vs: tuple[Var, ...], part: str, side: str) -> tuple[tuple[Var, bool], ...]:
    env = [v for v in vs if v.owner == "env"]
    if part == "init":
        cur = env if side == "env" else list(vs)
        return tuple((v, False) for v in cur)
    out = [(v, False) for v in vs]
    if part == "safety" and side == "env":
        return tuple(out + [(v, True) for v in env])
    return tuple(out + [(v, True) for v in vs])


@st.composite
def _pattern(draw, vs: tuple[Var, ...]) -> str:
    """An LTL pattern over current-state formulas, translated with a monitor."""
    refs = tuple((v, False) for v in vs)
    p = draw(formula(refs, 1))
    q = draw(formula(refs, 1))
    shape = draw(st.integers(0, 3))
    if shape == 0:
        return f"eventually ({q})"
    if shape == 1:
        return f"always (({p}) -> eventually ({q}))"
    return f"(({p}) {'U' if shape == 2 else 'W'} ({q}))"


def render(vs: tuple[Var, ...], props: list[tuple[str, str, str]]) -> str:
    """`.gr1` text from variables and (kind, part, formula) triples."""
    lines = [v.decl() for v in vs]
    prefix = {"init": "init ", "safety": "always ", "justice": "always eventually ",
              "pattern": ""}
    for kind, part, f in props:
        lines.append(f"{kind} {prefix[part]}{f}")
    return "\n".join(lines) + "\n"


@st.composite
def specs(draw, *, patterns: bool = True, wide: bool = False, depth: int = 2) -> str:
    """The text of a small random type-correct GR(1) spec.

    `wide`: any variable may be an integer or an enumeration (up to 81 states);
    `depth`: the nesting depth of the random formulas."""
    vs = draw(variables(wide=wide))
    props: list[tuple[str, str, str]] = []
    for side, kind in (("env", "assume"), ("sys", "guarantee")):
        for part in ("init", "safety", "justice"):
            # guarantees are drawn a little more often, so that few specs are trivial
            count = st.integers(0, 2) if side == "env" else st.sampled_from([0, 1, 1, 2, 2])
            for _ in range(draw(count)):
                refs = _refs(vs, part, side)
                if part == "safety" and draw(st.booleans()):
                    # the common shape of a safety rule: a trigger and a reaction
                    f = f"({draw(formula(refs, depth - 1))} -> {draw(formula(refs, depth - 1))})"
                else:
                    f = draw(formula(refs, depth))
                props.append((kind, part, f))
    if patterns and draw(st.integers(0, 6)) == 0:
        kind = draw(st.sampled_from(["assume", "guarantee"]))
        props.append((kind, "pattern", draw(_pattern(vs))))
    return render(vs, props)
