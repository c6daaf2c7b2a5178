"""The BDD backends behind one small interface: `dd.cudd` (default) and `dd.autoref`.

Following dd's own habit (`dd/_abc.py`), the operations the compiler and the
engine need are written once as a Protocol, and each backend is a thin
adapter.  Nodes are the backend's own node objects (they support `&`, `|`,
`~`, `^`, `==`); only manager-level operations go through the adapter.  A
third backend (Sylvan, BuDDy) is one more class.

The compiler creates the manager while bit-blasting, so the interface lives
here, upstream of `specc.synth`, which only uses it.
"""
from __future__ import annotations

from typing import Any, Collection, Iterator, Mapping, Protocol, Sequence, runtime_checkable

from specc.lang.errors import SpeccUsageError

__all__ = ["BDDBackend", "CuddBackend", "AutorefBackend", "make_backend", "BACKENDS"]

Node = Any


@runtime_checkable
class BDDBackend(Protocol):
    name: str
    true: Node
    false: Node
    bdd: Any  # the dd manager itself (dd.cudd.BDD, dd.autoref.BDD), for `let` on a cube

    def declare(self, names: Sequence[str]) -> None: ...
    def var(self, name: str) -> Node: ...
    def exist(self, names: Collection[str], u: Node) -> Node: ...
    def forall(self, names: Collection[str], u: Node) -> Node: ...
    def and_exists(self, u: Node, v: Node, names: Collection[str]) -> Node: ...
    def or_forall(self, u: Node, v: Node, names: Collection[str]) -> Node: ...
    def rename(self, u: Node, mapping: Mapping[str, str]) -> Node: ...
    def rename_disjoint(self, u: Node, mapping: Mapping[str, str]) -> Node: ...
    def ite(self, c: Node, t: Node, e: Node) -> Node: ...
    def xor(self, u: Node, v: Node) -> Node: ...
    def count(self, u: Node, care_vars: Collection[str]) -> int: ...
    def pick_iter(self, u: Node, care_vars: Collection[str]) -> Iterator[dict[str, bool]]: ...
    def support(self, u: Node) -> set[str]: ...
    def node_count(self) -> int: ...
    def group(self, pairs: Sequence[tuple[str, str]]) -> None: ...
    def statistics(self) -> dict[str, float]: ...
    def sift_growth(self, limit: float | None) -> float | None: ...


class _DDBackend:
    """What dd.cudd and dd.autoref share (they implement the same interface)."""

    name = "?"

    def __init__(self, manager):
        self.bdd = manager
        self.true = manager.true
        self.false = manager.false

    def declare(self, names: Sequence[str]) -> None:
        self.bdd.declare(*names)

    def var(self, name: str):
        return self.bdd.var(name)

    def exist(self, names, u):
        names = set(names)
        return self.bdd.exist(names, u) if names else u

    def forall(self, names, u):
        names = set(names)
        return self.bdd.forall(names, u) if names else u

    def and_exists(self, u, v, names):
        return self.exist(names, u & v)

    def or_forall(self, u, v, names):
        """forall names. (u | v), the dual of `and_exists`."""
        return self.forall(names, u | v)

    def rename(self, u, mapping):
        return self.bdd.let(dict(mapping), u) if mapping else u

    def rename_disjoint(self, u, mapping):
        """`rename` for a `u` that reads none of the new names (the caller checks: `Game.prime`).
        Here the same `let`; CUDD swaps instead."""
        return self.rename(u, mapping)

    def ite(self, c, t, e):
        return self.bdd.ite(c, t, e)

    def xor(self, u, v):
        return self.bdd.apply("xor", u, v)

    def count(self, u, care_vars) -> int:
        care = set(care_vars)
        if u == self.false:
            return 0
        support = self.support(u)
        extra = support - care
        if extra:
            u = self.exist(extra, u)
            support -= extra
        # CUDD counts in a double: count over the support, then scale by the care bits
        # it does not read in exact integers, so that e.g. 2,000 care bits of which a
        # few are read still count (a double ends near 2^1024)
        try:
            n = int(self.bdd.count(u, nvars=len(support)))
        except (RuntimeError, OverflowError) as e:  # dd: "overflow of integer type double"
            raise OverflowError(f"more than 2^1023 assignments ({e})") from None
        return n << (len(care) - len(support))

    def pick_iter(self, u, care_vars):
        # dd's pick_iter turns dynamic reordering off while it runs and back on only
        # when it is exhausted: a caller that takes the first assignment and drops the
        # iterator left reordering off for the rest of the process (a lint before the
        # fixpoint made one SYNTECH spec 40x slower).  Closing, or dropping, this
        # generator restores the setting.
        was = self.bdd.configure()["reordering"]
        inner = self.bdd.pick_iter(u, care_vars=set(care_vars))
        try:
            yield from inner
        finally:
            inner.close()
            self.bdd.configure(reordering=was)

    def support(self, u) -> set[str]:
        return set(self.bdd.support(u))

    def node_count(self) -> int:
        return len(self.bdd)

    def group(self, pairs) -> None:
        return None

    def statistics(self) -> dict[str, float]:
        """The manager's counters: `live_nodes` on every backend; CUDD adds `peak_live_nodes`,
        `reorderings` and `reordering_s` (all since the manager was made)."""
        return {"live_nodes": len(self.bdd)}

    def sift_growth(self, limit: float | None) -> float | None:
        """Set how far dynamic sifting lets the BDDs grow while it moves a variable (a
        factor; None leaves it); the previous factor, or None where the backend has
        no such bound (dd.autoref)."""
        return None


def _address_space_limit() -> int | None:
    """The address space this process may use (`ulimit -v`, RLIMIT_AS), None if unlimited.

    Under such a limit CUDD is told of it: its tables are sized for a quarter of it
    (dd's default, 1 GiB, would grow them into allocations the limit refuses: "CUDD:
    unable to allocate ..."), and its hard limit (`max_memory`, Cudd_SetMaxMemory) is
    half of it, the rest left to Python.  Past that CUDD's allocation fails cleanly,
    dd raises, and the CLI reports "out of memory" with exit 2.  docs/cli.md, "Limits"."""
    try:
        import resource
        soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # pragma: no cover - not POSIX
        return None
    if soft == resource.RLIM_INFINITY or soft <= 0:
        return None
    return soft


def cudd_manager(share: int = 2):
    """A fresh dd.cudd manager.  Under an address-space limit (`_address_space_limit`)
    its tables are sized for 1/(2 share) of it and CUDD's hard stop is 1/share of it, so
    that CUDD refuses cleanly (dd raises) before an allocation fails: CUDD's handler
    of a failed allocation ends the process with status 1, which reads as
    "unrealizable".  `share` is 2 for the solving manager, 4 for a second manager
    beside it (the code generator's, `codegen.model`)."""
    from .ddimport import import_dd
    import_dd("dd.cudd")  # without networkx: 0.15 s of start-up (ddimport.py)
    import dd.cudd as cudd
    limit = _address_space_limit()
    if limit is None:
        return cudd.BDD()
    m = cudd.BDD(max(16 * 2**20, min(2**30, limit // (2 * share))))
    m.configure(max_memory=limit // share)
    return m


class CuddBackend(_DDBackend):
    """CUDD through dd.cudd, dynamic reordering on (sifting)."""

    name = "cudd"

    def __init__(self):
        super().__init__(cudd_manager())  # sized for the address-space limit, if any
        import dd.cudd as cudd
        self._cudd = cudd
        self.bdd.configure(reordering=True)

    def and_exists(self, u, v, names):
        names = set(names)
        if not names:
            return u & v
        return self._cudd.and_exists(u, v, names)

    def rename_disjoint(self, u, mapping):
        # Cudd_bddSwapVariables exchanges each pair in one pass over `u`; when `u` reads
        # none of the new names that is the renaming, and much cheaper than the vector
        # compose of `let` (issue 13, technique 5).  dd's `_swap` checks that the pairs
        # are disjoint.
        return self.bdd._swap(u, dict(mapping)) if mapping else u

    def or_forall(self, u, v, names):
        # one Cudd_bddAndAbstract on the complements: the disjunction is never built
        names = set(names)
        if not names:
            return u | v
        return self._cudd.or_forall(u, v, names)

    def statistics(self) -> dict[str, float]:
        import warnings
        with warnings.catch_warnings():  # dd warns on every call that `mem` is in bytes now
            warnings.simplefilter("ignore", UserWarning)
            st = self.bdd.statistics()
        return {"live_nodes": st["n_nodes"], "peak_live_nodes": st["peak_live_nodes"],
                "reorderings": st["n_reorderings"], "reordering_s": st["reordering_time"]}

    def sift_growth(self, limit: float | None) -> float | None:
        # CUDD's max_growth (Cudd_SetMaxGrowth): sifting stops moving a variable once
        # the BDDs have grown by this factor in its moves
        old = self.bdd.configure()["max_growth"]
        if limit is not None:
            self.bdd.configure(max_growth=limit)
        return old

    def group(self, pairs) -> None:
        # keep each current bit next to its primed copy when CUDD reorders
        for cur, _nxt in pairs:
            try:
                self.bdd.group({cur: 2})
            except Exception:  # grouping is an optimisation only
                return


class AutorefBackend(_DDBackend):
    """dd's pure-Python BDDs (slower; no C extension needed)."""

    name = "autoref"

    def __init__(self):
        from .ddimport import import_dd
        import_dd("dd.autoref")  # without networkx (ddimport.py)
        import dd.autoref as autoref
        import dd.bdd

        class _Quiet(dd.bdd.BDD):
            # dd.bdd asserts at deletion that no node is still referenced; when the
            # garbage collector breaks a reference cycle (a traceback holding a game,
            # say) it may delete the manager before its nodes, and the assertion then
            # fires as an "exception ignored in __del__".  Nothing is wrong: skip it.
            def __del__(self):
                pass

        manager = autoref.BDD()
        manager._bdd.__class__ = _Quiet
        super().__init__(manager)


BACKENDS = {"cudd": CuddBackend, "autoref": AutorefBackend}


def make_backend(name: str = "cudd") -> BDDBackend:
    try:
        cls = BACKENDS[name]
    except KeyError:
        raise SpeccUsageError(f"unknown BDD backend {name!r}; choose one of: "
                              + ", ".join(BACKENDS), code="E061") from None
    return cls()
