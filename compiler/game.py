"""The GR(1) game: a classified spec bit-blasted into BDDs, and the compile pipeline.

`compile_spec` chains the passes: elaborate (names, constants, macros,
quantifiers, types) -> classify (GR(1) parts, LTL monitors) -> bit-blast.
Variables are declared in spec order with each current bit immediately
followed by its primed copy (interleaved order; CUDD reorders dynamically and
keeps the pairs grouped).  Domain constraints for codes that encode no value
are conjoined to the owner's init (current bits) and safety (next bits).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

from specc.lang import ast as A
from specc.lang import parse
from specc.lang.errors import Diagnostic

from . import lint, monitor_complete
from .bdd import BDDBackend, Node, make_backend
from .bitblast import Blaster
from .elaborate import elaborate
from .symbols import Variable
from .temporal import GR1Spec, classify

__all__ = ["Game", "compile_spec", "compile_text", "build_game"]


@dataclass
class Game:
    """A bit-blasted GR(1) game over env inputs x and sys outputs y.

    `env_safety`/`sys_safety` are kept as lists of conjuncts (a partitioned
    transition relation); `rho_env`/`rho_sys` are their conjunctions.
    Justice lists are never empty (`true` stands for "no goal").
    `constraint_bdds[k]` is the BDD of `spec.constraints[k]` (without the domain
    constraints), kept so that a game over a subset of the constraints (the
    unrealizable cores of `synth.core`) is built without bit-blasting again.
    """

    bdd: BDDBackend
    spec: GR1Spec
    variables: list[Variable]
    env_init: Node
    sys_init: Node
    env_safety: list[Node]
    sys_safety: list[Node]
    env_justice: list  # of (name, BDD)
    sys_justice: list
    env_dom: Node
    sys_dom: Node
    warnings: list[Diagnostic] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    constraint_bdds: list[Node] = field(default_factory=list)

    # ---- variable sets (bit names)
    def _bits(self, owner: str, nxt: bool) -> list[str]:
        out = []
        for v in self.variables:
            if v.owner == owner:
                out += v.next_bits if nxt else v.bits
        return out

    @property
    def x(self) -> list[str]:
        return self._bits("env", False)

    @property
    def y(self) -> list[str]:
        return self._bits("sys", False)

    @property
    def xp(self) -> list[str]:
        return self._bits("env", True)

    @property
    def yp(self) -> list[str]:
        return self._bits("sys", True)

    @property
    def rho_env(self):
        r = self.bdd.true
        for c in self.env_safety:
            r &= c
        return r

    @property
    def rho_sys(self):
        r = self.bdd.true
        for c in self.sys_safety:
            r &= c
        return r

    def prime(self, u, *, swap: bool = True):
        """Rename current bits to next bits.

        By variable swap (`rename_disjoint`: Cudd_bddSwapVariables on CUDD) when `u`
        reads no next bit, which a set of states never does; else (and with
        `swap=False`, the baseline engine's way) by composition (`rename`, dd's `let`).
        The support check is what makes the swap sound for every caller: a swap would
        also turn next bits into current ones.  It costs one pass over `u`, less than
        the swap, and far less than a compose (bench/gr1.py)."""
        mapping, primed = self._prime_map
        if swap and not (self.bdd.support(u) & primed):
            return self.bdd.rename_disjoint(u, mapping)
        return self.bdd.rename(u, mapping)

    @cached_property
    def _prime_map(self) -> tuple[dict[str, str], frozenset[str]]:
        # (current bit -> next bit, the next bits): built once, `prime` runs thousands of times
        mapping = {b: b + "'" for b in self.x + self.y}
        return mapping, frozenset(mapping.values())

    @property
    def dom(self):
        return self.env_dom & self.sys_dom

    def var(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def decode(self, bits: dict[str, bool], *, primed: bool = False) -> dict:
        """Spec-level values of the variables assigned in `bits`."""
        out = {}
        for v in self.variables:
            names = v.next_bits if primed else v.bits
            if all(n in bits for n in names):
                out[v.name] = v.decode(bits, primed=primed)
        return out

    def encode(self, values: dict, *, primed: bool = False):
        """The BDD of the assignment `values` (spec names to spec values)."""
        u = self.bdd.true
        for name, value in values.items():
            var = self.var(name)
            for bit, on in var.encode(value).items():
                b = self.bdd.var(bit + "'" if primed else bit)
                u &= b if on else ~b
        return u

    def shape(self) -> dict:
        """Counts for the human summary and the JSON output."""
        env = [v for v in self.variables if v.owner == "env"]
        sys_ = [v for v in self.variables if v.owner == "sys"]
        part = self.spec.part
        return {
            "env": {"variables": len(env), "bits": sum(v.nbits for v in env),
                    "init": len(part("env", "init")), "safety": len(part("env", "safety")),
                    "justice": len(part("env", "justice"))},
            "sys": {"variables": len(sys_), "bits": sum(v.nbits for v in sys_),
                    "init": len(part("sys", "init")), "safety": len(part("sys", "safety")),
                    "justice": len(part("sys", "justice"))},
            "monitors": len(self.spec.monitors),
        }


def build_game(spec: GR1Spec, *, backend: str | BDDBackend = "cudd",
               check_ranges: bool = True) -> Game:
    """Bit-blast a classified spec into a `Game`."""
    t0 = time.perf_counter()
    bdd = make_backend(backend) if isinstance(backend, str) else backend
    order = []
    for v in spec.variables:
        for cur, nxt in zip(v.bits, v.next_bits):
            order += [cur, nxt]
    bdd.declare(order)
    bdd.group(list(zip(order[::2], order[1::2])))
    varmap = {v.name: v for v in spec.variables}
    bl = Blaster(bdd, varmap)
    dom = {side: (bdd.true, bdd.true) for side in ("env", "sys")}
    for v in spec.variables:
        cur, nxt = dom[v.owner]
        dom[v.owner] = (cur & bl.domain(v, False), nxt & bl.domain(v, True))
    care = dom["env"][0] & dom["env"][1] & dom["sys"][0] & dom["sys"][1]

    parts: dict[tuple[str, str], list] = {}
    warnings = list(spec.warnings)
    bdds = []
    for c in spec.constraints:
        u = bl.formula(c.formula)
        bdds.append(u)
        parts.setdefault((c.side, c.part), []).append((c.name, u))
        if check_ranges:
            warnings += bl.check_ranges(c.formula, u, care, c.name, c.loc)

    def conj(side, part):
        r = bdd.true
        for _n, u in parts.get((side, part), []):
            r &= u
        return r

    env_safety = [u for _n, u in parts.get(("env", "safety"), [])] + [dom["env"][1]]
    sys_safety = [u for _n, u in parts.get(("sys", "safety"), [])] + [dom["sys"][1]]
    env_just = parts.get(("env", "justice")) or [("true", bdd.true)]
    sys_just = parts.get(("sys", "justice")) or [("true", bdd.true)]
    game = Game(bdd, spec, list(spec.variables),
                conj("env", "init") & dom["env"][0], conj("sys", "init") & dom["sys"][0],
                env_safety, sys_safety, env_just, sys_just, dom["env"][0], dom["sys"][0],
                warnings, constraint_bdds=bdds)
    game.timings["bitblast"] = time.perf_counter() - t0
    return game


def compile_spec(spec: A.Spec, *, defines: dict[str, int] | None = None,
                 backend: str | BDDBackend = "cudd", check_ranges: bool = True) -> Game:
    """Elaborate, classify and bit-blast a parsed spec."""
    t0 = time.perf_counter()
    model = elaborate(spec, defines)
    gr1 = classify(model)
    t1 = time.perf_counter()
    game = build_game(gr1, backend=backend, check_ranges=check_ranges)
    game.timings["elaborate"] = t1 - t0
    # the lints that need no solving (lint.py): constant constraints, unused names
    t2 = time.perf_counter()
    game.warnings += (lint.constant_constraints(game, imported=lint.is_imported(spec))
                      + lint.unused_names(spec, model))
    if spec.monitors:  # Spectra's monitors: each must have a value in every state
        game.warnings += monitor_complete.incomplete_monitors(game, spec.monitors)
    game.timings["lint"] = time.perf_counter() - t2
    return game


def compile_text(text: str, file: str = "<input>", **kw) -> Game:
    """Parse and compile `.gr1` source text."""
    t0 = time.perf_counter()
    spec = parse(text, file)
    t1 = time.perf_counter()
    game = compile_spec(spec, **kw)
    game.timings["parse"] = t1 - t0
    return game
