"""The Slugs explicit-strategy JSON layout (`slugs --explicitStrategy --jsonOutput`).

Slugs writes (`src/extensionExtractExplicitStrategy.hpp`, JSON code by johnyf):

    {"version": 0,
     "slugs": "0.0.1",

     "variables": ["a", "x@0.0.5", "x@1", "x@2", "b"],

     "nodes": {
    "0": {
    \t"rank": 0,
    \t"state": [0, 1, 0, 1, 1],
    \t"trans": [1, 2]
    },
    ...
    }}

`variables` are the Boolean variables of the game, inputs first, then outputs
(the order of Slugs' `[INPUT]` and `[OUTPUT]` sections); an integer `x : lo..hi`
is the bits `x@0.lo.hi`, `x@1`, ..., least significant first, holding
`x - lo` (Slugs' `StructuredSlugsParser/compiler.py`; a one-value range has no
bit).  `state` gives each variable's bit as 0 or 1, in that order; `trans` the
successor node ids; `rank` is the index of the system goal the strategy pursues
from the node (Slugs' `current.second`, the strategy's memory; not the fixpoint
rank).  Node ids count from 0 breadth-first, the initial nodes first.

specc writes the same layout, byte for byte in Slugs' whitespace, from the spec
variable names (array elements as `O[2]`, monitor variables as `__...`), with
enumerations as integers over their value indices (`c@0.0.2`, `c@1`), and one
more top-level key that Slugs' readers ignore: `"specc": {"consts", "initial",
"sha256", "spec", "version"}` (the constants after `-D`, the initial node ids,
the SHA-256 of the spec's text, its file name, specc's version; no time).  A minimised machine (`specc.synth.minimize`) has
no inputs in its nodes; it is written unfolded, one Slugs node per (class, last
inputs) pair, which is what a Slugs reader expects; `rank` is then the least goal
among the merged nodes.  `from_slugs_json` reads the layout back into a `Machine`.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
import json

from specc.compiler import Game, Variable
from specc.synth.initial import InitSemantics
from specc.synth.machine import Machine, State, Transition, as_machine, breadth_first, value_order

__all__ = ["to_slugs_json", "from_slugs_json", "slugs_bit_names", "spec_digest", "stamp"]


def _specc_version() -> str:
    """specc's version (from the installed distribution, the one `specc --version` prints)."""
    try:
        return importlib.metadata.version("specc")
    except importlib.metadata.PackageNotFoundError:  # running from a tree that is not installed
        return "unknown"


def stamp(game: Game) -> dict:
    """What generated files carry instead of a time: specc's version, the spec's file
    name (last path component), the SHA-256 of its text and its constants (after -D)."""
    consts = {str(k): v for k, v in game.spec.consts.items() if isinstance(v, (bool, int, str))}
    return {"version": _specc_version(),
            "spec": game.spec.file.replace("\\", "/").rsplit("/", 1)[-1] or "<input>",
            "sha256": spec_digest(game), "consts": dict(sorted(consts.items()))}


def spec_digest(game: Game) -> str:
    """The SHA-256 of the spec's source text (the stamp of generated files)."""
    return hashlib.sha256(game.spec.source.encode("utf-8")).hexdigest()


def slugs_bit_names(var: Variable) -> list[str]:
    """Slugs' names of the bits of `var`, least significant first."""
    if var.kind == "bool":
        return [var.name]
    lo, hi = (var.lo, var.hi) if var.kind == "int" else (0, len(var.values) - 1)
    return [f"{var.name}@{i}" + (f".{lo}.{hi}" if i == 0 else "") for i in range(var.nbits)]


def _bits(var: Variable, value) -> list[int]:
    ok = (value in var.values if var.kind == "enum" else isinstance(value, bool)
          if var.kind == "bool" else isinstance(value, int) and var.lo <= value <= var.hi)
    if not ok:
        raise ValueError(f"{var.name} = {value!r} is outside its type {var.type_text()}")
    enc = var.encode(value)
    return [int(enc[b]) for b in var.bits]


def _unfold(machine: Machine) -> tuple[list[dict], list[int], list[list[int]], list[int]]:
    """Slugs nodes of a minimised machine: (class, last inputs), breadth-first from the reset.

    Returns the states (inputs and outputs), ranks, successor lists and initial ids.
    """
    inputs = machine.inputs

    def key(d):
        return tuple(d[i] for i in inputs)

    starts = sorted(((key(d), c) for c, s in enumerate(machine.states) for d in s.initial_inputs),
                    key=lambda s: (value_order(s[0]), s[1]))

    def moves(pair):
        c, _k = pair
        return [(t, kk) for kk, t in sorted(((key(d), t.target) for t in machine.transitions[c]
                                             for d in t.inputs), key=lambda m: value_order(m[0]))]

    ids = breadth_first(((c, k) for k, c in starts), moves)
    initial = [ids[c, k] for k, c in starts]
    states, ranks, trans = [], [], []
    for c, k in ids:  # in number order
        node = machine.states[c]
        states.append({**dict(zip(inputs, k)), **node.values})
        ranks.append(node.goal)
        trans.append([ids[p] for p in moves((c, k))])
    return states, ranks, trans, initial


def to_slugs_json(machine: Machine, game: Game) -> str:
    """The strategy `machine` (from `explicit` or `minimize`) in Slugs' JSON layout."""
    machine = as_machine(machine)
    names = list(machine.inputs) + list(machine.outputs)
    variables = [game.var(n) for n in names]
    if machine.minimized:
        states, ranks, trans, initial = _unfold(machine)
    else:
        order = range(len(machine.states))
        states = [dict(machine.states[n].values) for n in order]
        ranks = [machine.states[n].goal for n in order]
        trans = [sorted(machine.successors(n)) for n in order]
        initial = [n for n in order if machine.states[n].initial]
    bit_names = [b for v in variables for b in slugs_bit_names(v)]
    meta = {**stamp(game), "initial": initial}
    out = ['{"version": 0,\n "slugs": "0.0.1",\n "specc": ', json.dumps(meta, sort_keys=True),
           ',\n\n "variables": [', ", ".join(json.dumps(b) for b in bit_names), '],\n\n "nodes": {\n']
    for n, (state, rank, succ) in enumerate(zip(states, ranks, trans)):
        bits = [bit for v in variables for bit in _bits(v, state[v.name])]
        out.append(f'"{n}": {{\n\t"rank": {rank},\n\t"state": [{", ".join(map(str, bits))}],\n'
                   f'\t"trans": [{", ".join(map(str, succ))}]\n}}')
        out.append(",\n\n" if n + 1 < len(states) else "\n\n")
    out.append("}}\n")
    return "".join(out)


def _decode_names(names: list[str]) -> list[tuple[str, str, int, int]]:
    """(variable, kind, lo, bit index) per Slugs bit name; kind "bool" or "int"."""
    out = []
    bounds: dict[str, int] = {}
    for name in names:
        if "@" not in name:
            out.append((name, "bool", 0, 0))
            continue
        base, rest = name.rsplit("@", 1)
        parts = rest.split(".")
        try:
            i = int(parts[0])
            if i == 0:
                if len(parts) != 3:
                    raise ValueError
                bounds[base] = int(parts[1])
            elif len(parts) != 1:
                raise ValueError
        except ValueError:
            raise ValueError(f"bad Slugs bit name {name!r} (expected x@0.lo.hi or x@i)") from None
        if base not in bounds:
            raise ValueError(f"bit {name!r} comes before {base}@0.lo.hi")
        out.append((base, "int", bounds[base], i))
    return out


def from_slugs_json(text: str, game: Game | None = None, *,
                    init: InitSemantics | str | None = None) -> Machine:
    """Read Slugs' explicit-strategy JSON into a `Machine` of the explicit form.

    States are the node ids (which must be 0, 1, ..., n-1, as Slugs numbers them),
    each with its `rank` as the goal and its `values` (variable -> value: Booleans
    from plain names, integers from `x@...` bits).  With `game`, values are typed as
    the spec declares them (enumeration names, Booleans), one-value variables, which
    have no bits, are filled in, and the machine knows its inputs and outputs like
    one from `explicit` (so `minimize`, `check_equivalent` and `to_dot` take it);
    without it, the inputs and outputs are unknown (empty).  `initial` comes from
    specc's `"specc"` key (Slugs' own files have none: no state is then initial).
    The file does not say which initial-condition reading the strategy was solved
    for: pass it as `init` if you know it (`verify.check` needs it).
    """
    doc = json.loads(text)
    for k in ("variables", "nodes"):
        if k not in doc:
            raise ValueError(f"not a Slugs explicit strategy: no {k!r} key")
    names = list(doc["variables"])
    decoded = _decode_names(names)
    meta = doc.get("specc", {})
    initial = set(meta.get("initial", ()))
    ids = sorted(doc["nodes"], key=int)
    states = []
    for sid in ids:
        node = doc["nodes"][sid]
        bits = node["state"]
        if len(bits) != len(names):
            raise ValueError(f"node {sid}: {len(bits)} bits for {len(names)} variables")
        state: dict = {}
        for (var, kind, lo, i), bit in zip(decoded, bits):
            if kind == "bool":
                state[var] = bool(bit)
            else:
                state[var] = state.get(var, lo) + (int(bit) << i)
        if game is not None:
            state = _typed(game, state)
        states.append(State(state, (node["rank"],), int(sid) in initial))
    if [int(sid) for sid in ids] != list(range(len(ids))):
        raise ValueError("not a Slugs explicit strategy: the node ids are not 0, 1, ..., n-1")
    trans: list[tuple[Transition, ...]] = []
    for sid in ids:
        targets: dict[int, None] = {}  # each once, in the file's order
        for t in doc["nodes"][sid]["trans"]:
            if str(t) not in doc["nodes"]:
                raise ValueError(f"node {sid} moves to {t}, which is not a node")
            targets.setdefault(int(t))
        trans.append(tuple(Transition(t) for t in targets))
    present = list(dict.fromkeys(var for var, _k, _lo, _i in decoded))
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    if game is not None:
        known = set(present) | {v.name for v in game.variables if v.nbits == 0}
        present = [v.name for v in game.variables if v.name in known]
        inputs = tuple(v.name for v in game.variables if v.owner == "env" and v.name in known)
        outputs = tuple(v.name for v in game.variables if v.owner == "sys" and v.name in known)
    return Machine(spec=game.spec.file if game is not None else str(meta.get("spec", "")),
                   init=None if init is None else InitSemantics.parse(init),
                   variables=tuple(present), inputs=inputs, outputs=outputs,
                   states=tuple(states), transitions=tuple(trans))


def _typed(game: Game, state: dict) -> dict:
    out = {}
    for v in game.variables:
        if v.name in state:
            x = state[v.name]
            if v.kind != "bool" and not 0 <= x - (v.lo if v.kind == "int" else 0) < v.size:
                raise ValueError(f"{v.name} = {x} is outside its type {v.type_text()}")
            out[v.name] = (bool(x) if v.kind == "bool" else
                           v.values[x] if v.kind == "enum" else x)
        elif v.nbits == 0:
            out[v.name] = v.domain()[0]
    for name, x in state.items():  # names the game does not know (e.g. a hidden memory)
        out.setdefault(name, x)
    return out
