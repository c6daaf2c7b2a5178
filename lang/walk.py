"""Walks over formula trees and DAGs with an explicit stack: bottom-up, and in pre-order.

    fold(root, children, combine, memo=None, key=id) -> value of root
    postorder(root, children, key=id) -> [node, ...]   children before parents
    preorder(roots, children, key=id) -> iterator      parents before children

Formulas are too deep for Python's recursion (an imported Slugs formula can nest
thousands of levels), and many are DAGs (a subformula shared by several parents,
as Slugs' memory buffers and the compiler's interned nodes are), so every pass that
computes something of each subformula from those of its children walks this way,
and every pass that only visits the nodes (a formula's variables, the defines a spec
uses) walks `preorder`.  This module owns those walks; the printer, the Slugs
importer, integer recovery and `specc.compiler` (`ir.walk`, `export_slugs`) use them.
It knows nothing of the node types: the caller says what a node's children are.
"""
from __future__ import annotations

from typing import Callable, Hashable, Iterable, Iterator, Sequence, TypeVar

__all__ = ["fold", "postorder", "preorder"]

N = TypeVar("N")
V = TypeVar("V")


def fold(root: N, children: Callable[[N], Sequence[N]], combine: Callable[[N, list[V]], V],
         memo: dict | None = None, key: Callable[[N], Hashable] = id) -> V:
    """`combine(n, [the values of children(n)])` at `root`, computed bottom-up.

    A node reached more than once is combined once: its value is kept in `memo`
    under `key(n)`.  A caller may pass its own `memo` to share values between calls
    (with the default key, `id`, it must then keep the nodes alive).  `children` is
    called once per node, before its children are walked; `combine` after all of
    them, in post-order.  Siblings are walked last first (the order a stack pops
    them in): a `combine` with side effects (fresh names, appended defines) sees
    that order, which is the order these passes have always numbered things in.
    """
    memo = {} if memo is None else memo
    # (node, None): not yet expanded; (node, kids): its kids are done, combine it
    stack: list[tuple[N, Sequence[N] | None]] = [(root, None)]
    while stack:
        n, kids = stack.pop()
        if kids is not None:
            memo[key(n)] = combine(n, [memo[key(k)] for k in kids])
            continue
        if key(n) in memo:
            continue
        kids = tuple(children(n))
        stack.append((n, kids))
        stack.extend((k, None) for k in kids)
    return memo[key(root)]


def postorder(root: N, children: Callable[[N], Sequence[N]],
              key: Callable[[N], Hashable] = id) -> list[N]:
    """Every node reachable from `root` once, children before parents (siblings last
    first, as in `fold`)."""
    order: list[N] = []
    fold(root, children, lambda n, _values: order.append(n), {}, key)
    return order


def preorder(roots: Iterable[N], children: Callable[[N], Sequence[N]],
             key: Callable[[N], Hashable] = id) -> Iterator[N]:
    """Every node reachable from `roots` once, each before its children, depth first and
    left to right (the first root first); lazily, so a search may stop early."""
    stack = list(roots)[::-1]
    seen: set = set()
    while stack:
        n = stack.pop()
        if key(n) in seen:
            continue
        seen.add(key(n))
        yield n
        stack.extend(reversed(tuple(children(n))))
