"""Concrete evaluation of IR formulas: a formula compiled into a Python function.

The BDDs of `game.py` answer questions about *sets* of states; a runtime monitor
or a trace test asks about *one* step: does this pair of states satisfy this
constraint?  Building a BDD cube and intersecting for every step is slow, so each
formula is compiled once into a Python function

    f(c, n) -> bool      c, n: the current and next state, variable name -> code

where a code is what the IR computes with (`ir.py`): a Boolean as `bool`, an
integer as its value, an enumeration as the index of its value name.  The
function is generated as Python source (one expression, compiled by `compile`),
which runs at the speed of Python arithmetic; a formula too deep for Python's
parser falls back to a tree of closures with the same meaning.  Integer
arithmetic is exact, as in the IR: nothing wraps.

`codes(variables, values)` turns a state in spec values (`True`, `3`, `"work"`)
into codes; `decode` goes back.
"""
from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping

from . import ir
from .symbols import Variable

__all__ = ["compile_formula", "evaluate", "codes", "decode", "Evaluator"]

Evaluator = Callable[[Mapping, Mapping], bool]

_CMP = {"=": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}


def _src(f, env: list) -> str:
    """Python source of `f`; state reads are `c[...]`/`n[...]` (names via `env`)."""
    if isinstance(f, ir.BConst):
        return "True" if f.value else "False"
    if isinstance(f, (ir.BVar, ir.IVar)):
        env.append(f.name)
        return f"{'n' if f.nxt else 'c'}[_k{len(env) - 1}]"
    if isinstance(f, ir.IConst):
        return repr(f.value)
    if isinstance(f, ir.Not):
        return f"(not {_src(f.arg, env)})"
    if isinstance(f, ir.And):
        return "(" + " and ".join(_src(a, env) for a in f.args) + ")"
    if isinstance(f, ir.Or):
        return "(" + " or ".join(_src(a, env) for a in f.args) + ")"
    if isinstance(f, ir.Xor):
        return f"(bool({_src(f.left, env)}) != bool({_src(f.right, env)}))"
    if isinstance(f, ir.Iff):
        return f"(bool({_src(f.left, env)}) == bool({_src(f.right, env)}))"
    if isinstance(f, ir.Cmp):
        return f"({_src(f.left, env)} {_CMP[f.op]} {_src(f.right, env)})"
    if isinstance(f, ir.Add):
        return f"({_src(f.left, env)} + {_src(f.right, env)})"
    if isinstance(f, ir.Mul):
        return f"({f.factor} * {_src(f.arg, env)})"
    raise TypeError(f"cannot evaluate {type(f).__name__} on one step (a temporal operator "
                    "left after classification?)")


def _closure(f) -> Callable[[Mapping, Mapping], int]:
    """The same meaning as `_src`, as nested closures (no depth limit of the parser);
    a closure returns a bool or an int (a bool is an int)."""
    if isinstance(f, ir.BConst):
        b = f.value
        return lambda c, n: b
    if isinstance(f, ir.IConst):
        v = f.value
        return lambda c, n: v
    if isinstance(f, (ir.BVar, ir.IVar)):
        name = f.name
        if f.nxt:
            return lambda c, n: n[name]
        return lambda c, n: c[name]
    if isinstance(f, ir.Not):
        a = _closure(f.arg)
        return lambda c, n: not a(c, n)
    if isinstance(f, ir.And):
        args = [_closure(a) for a in f.args]
        return lambda c, n: all(a(c, n) for a in args)
    if isinstance(f, ir.Or):
        args = [_closure(a) for a in f.args]
        return lambda c, n: any(a(c, n) for a in args)
    if isinstance(f, (ir.Xor, ir.Iff, ir.Cmp, ir.Add)):
        left, right = _closure(f.left), _closure(f.right)
        if isinstance(f, ir.Xor):
            return lambda c, n: bool(left(c, n)) != bool(right(c, n))
        if isinstance(f, ir.Iff):
            return lambda c, n: bool(left(c, n)) == bool(right(c, n))
        if isinstance(f, ir.Add):
            return lambda c, n: left(c, n) + right(c, n)
        op = {"=": int.__eq__, "!=": int.__ne__, "<": int.__lt__, "<=": int.__le__,
              ">": int.__gt__, ">=": int.__ge__}[f.op]
        return lambda c, n: op(int(left(c, n)), int(right(c, n)))
    if isinstance(f, ir.Mul):
        k, a = f.factor, _closure(f.arg)
        return lambda c, n: k * a(c, n)
    raise TypeError(f"cannot evaluate {type(f).__name__} on one step")


def compile_formula(f: ir.Formula, name: str = "formula") -> Evaluator:
    """`f` as a function of (current codes, next codes) returning a bool."""
    env: list[str] = []
    try:
        body = _src(f, env)
        code = compile(f"def _f(c, n):\n    return bool({body})\n", f"<{name}>", "exec")
    except (RecursionError, SyntaxError, MemoryError):  # too deep for Python's parser
        g = _closure(f)
        return lambda c, n: bool(g(c, n))
    ns: dict[str, Any] = {f"_k{i}": k for i, k in enumerate(env)}
    exec(code, ns)  # noqa: S102 - the source is generated from the IR above, never user text
    return ns["_f"]


def evaluate(f: ir.Formula, cur: Mapping, nxt: Mapping | None = None) -> bool:
    """Evaluate `f` once on codes (compile it with `compile_formula` to do it often)."""
    return bool(_closure(f)(cur, nxt or {}))


def codes(variables: Iterable[Variable], values: Mapping) -> dict:
    """Spec values (bool, int, enum name) -> codes, for the variables present in `values`."""
    out = {}
    for v in variables:
        if v.name not in values:
            continue
        x = values[v.name]
        if v.kind == "enum":
            out[v.name] = v.values.index(x) if isinstance(x, str) else int(x)
        elif v.kind == "bool":
            out[v.name] = bool(x)
        else:
            out[v.name] = int(x)
    return out


def decode(variables: Iterable[Variable], code: Mapping) -> dict:
    """Codes -> spec values (the inverse of `codes`)."""
    out = {}
    for v in variables:
        if v.name in code:
            x = code[v.name]
            out[v.name] = v.values[x] if v.kind == "enum" else (bool(x) if v.kind == "bool" else x)
    return out
