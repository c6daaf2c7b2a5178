"""The strategy drawn with Graphviz: DOT source from the `graphviz` package, svg/png by `dot`.

`to_dot(machine, game)` draws a machine from `explicit` or `minimize`:

- a point `reset` with an edge to each initial node, labelled `inputs / outputs`
  (what `reset(inputs)` answers);
- one box per node: its id and goal (the memory), then, for an explicit machine,
  its inputs, then its outputs;
- one edge per move, labelled `inputs / outputs` in spec names: a Boolean as `x`
  or `!x`, others as `x=v`; a minimised edge taken by several inputs lists them
  as cubes (`BL∈3..5 O[2]`), one per line, merged exactly (a cube is a set of
  valuations that is a product of value sets; variables any value is allowed for
  are left out, `*` is every input).  The outputs are those of the target node.

Monitor variables (`__...`) are left out of labels unless `show_monitors`.
A machine with more than `max_nodes` nodes, any machine when `group_by` is
given, or when `summary=True`, is drawn as a summary: one box per group of
nodes, saying how many nodes it groups, and one edge per pair of groups with
the number of moves.  The groups are the nodes with the same value of the
variable `group_by`; by default, the nodes with the same outputs when at most
`SUMMARY_BOXES` output valuations occur, else the nodes with the same value of
the non-monitor variable the labels may show with the most values that occur,
at most `max_nodes`, the first such in spec order.

Graphviz lays a labelled machine out in one long row: beyond a few dozen nodes
the picture is tens of thousands of pixels wide and unreadable (the arbiter's
48 minimised states: 27,637 x 3,867 px).  `readable(machine)` says whether
the full picture stays within `PICTURE_STATES` nodes and `PICTURE_EDGES`
edges; `specc synth --picture auto` (the default) draws the summary otherwise.

The source is deterministic (nodes, edges and labels in a fixed order) and
starts with a comment naming specc's version and the spec's SHA-256, never a
time.  Whatever the file name and the names hold, the comment stays one line
and a label shows them as written (`_text`: backslashes and quotes escaped).
`render(source, "svg")` runs the Graphviz `dot` program.
"""
from __future__ import annotations

import shutil
import subprocess
from collections import defaultdict
from typing import Mapping, Sequence

import graphviz

from specc.lang.errors import SpeccError
from specc.lang.quoting import printable
from specc.compiler import Game, Variable
from specc.synth.machine import Machine, as_machine, value_order

from .slugs_json import stamp

__all__ = ["to_dot", "render", "require_dot", "readable", "GraphvizNotFound", "FORMATS",
           "PICTURE_STATES", "PICTURE_EDGES", "SUMMARY_BOXES"]

FORMATS = ("svg", "png", "pdf")
PICTURE_STATES = 24  # the most nodes `readable` draws in full
PICTURE_EDGES = 64  # and edges (one per pair of nodes with a move)
SUMMARY_BOXES = 24  # the most groups of equal outputs a summary draws by default
NL = "\\n"  # DOT's line break inside a label (kept as an escape, one line per statement)


class GraphvizNotFound(SpeccError, RuntimeError):
    """The Graphviz `dot` program, needed to render svg/png, is not installed."""

    code = "E065"


def _text(value) -> str:
    """A name or value for a DOT label: one line (`printable`), with backslashes and
    quotes escaped, so that it shows as written and never ends the quoted label or
    reads as a DOT escape (`\\n`, `\\N`, `\\G`)."""
    return printable(str(value)).replace("\\", "\\\\").replace('"', '\\"')


def _literal(var: Variable, value) -> str:
    if var.kind == "bool":
        return _text(var.name) if value else "!" + _text(var.name)
    return f"{_text(var.name)}={_text(value)}"


def _valuation(variables: list[Variable], values: Mapping) -> str:
    return " ".join(_literal(v, values[v.name]) for v in variables) or "*"


def _value_set(var: Variable, values: frozenset) -> str:
    dom = var.domain()
    if var.kind == "int":
        xs = sorted(values)
        if xs == list(range(xs[0], xs[-1] + 1)):
            return f"{_text(var.name)}∈{xs[0]}..{xs[-1]}"
    return _text(var.name) + "∈{" + ",".join(_text(x) for x in dom if x in values) + "}"


def _cubes(variables: list[Variable], keys: list[tuple]) -> list[tuple]:
    """An exact cover of the valuations `keys` by cubes (tuples of value sets).

    Two cubes that agree on all variables but one are merged (their union is a
    cube) until no pair merges; the cubes are then disjoint and cover `keys`.
    """
    cubes = [tuple(frozenset([x]) for x in k) for k in keys]
    merged = True
    while merged:
        merged = False
        for pos in range(len(variables)):
            groups: dict = defaultdict(list)
            for c in cubes:
                groups[c[:pos] + c[pos + 1:]].append(c)
            if any(len(g) > 1 for g in groups.values()):
                merged = True
                cubes = []
                for rest, g in groups.items():
                    union = frozenset().union(*(c[pos] for c in g))
                    cubes.append(rest[:pos] + (union,) + rest[pos:])
    return sorted(cubes, key=lambda c: [sorted(value_order(tuple(s))) for s in c])


def _cube_text(variables: list[Variable], cube: tuple) -> str:
    parts = []
    for v, vals in zip(variables, cube):
        if len(vals) == v.size:
            continue
        parts.append(_literal(v, next(iter(vals))) if len(vals) == 1 else _value_set(v, vals))
    return " ".join(parts) or "*"


def _inputs_text(shown: list[Variable], dicts: Sequence[Mapping]) -> str:
    keys = sorted({tuple(d[v.name] for v in shown) for d in dicts}, key=value_order)
    if len(keys) == 1:
        return _valuation(shown, dict(zip([v.name for v in shown], keys[0])))
    return NL.join(_cube_text(shown, c) for c in _cubes(shown, keys))


def _stamp(game: Game) -> str:
    st = stamp(game)
    consts = ", ".join(f"{k}={v}" for k, v in st["consts"].items()) or "(none)"
    # the comment line `// ...`: one line whatever the file name holds
    return printable(f"specc {st['version']}: strategy of {st['spec']} (sha256 {st['sha256']}; "
                     f"consts {consts})")


def readable(machine: Machine) -> bool:
    """Whether the full picture of `machine` is small enough to read (at most
    `PICTURE_STATES` nodes and `PICTURE_EDGES` edges)."""
    machine = as_machine(machine)
    edges = sum(len(ts) for ts in machine.transitions)
    return len(machine.states) <= PICTURE_STATES and edges <= PICTURE_EDGES


def to_dot(machine: Machine, game: Game, *, group_by: str | None = None,
           max_nodes: int = 200, show_monitors: bool = False,
           summary: bool | None = None) -> str:
    """The DOT source of the strategy `machine` (from `explicit` or `minimize`):
    the summary if `summary` (default: if `group_by` is given or the machine has
    more than `max_nodes` nodes), else every node and move."""
    machine = as_machine(machine)
    minimized = machine.minimized

    def shown(names):
        vs = [game.var(n) for n in names]
        return [v for v in vs if show_monitors or not v.name.startswith("__")]

    inputs, outputs = shown(machine.inputs), shown(machine.outputs)
    if summary is None:
        summary = group_by is not None or len(machine.states) > max_nodes
    if summary:
        return _summary(machine, game, inputs, outputs, group_by, max_nodes)
    dot = graphviz.Digraph("strategy", comment=_stamp(game),
                           graph_attr={"rankdir": "LR"},
                           node_attr={"shape": "box", "fontname": "monospace"},
                           edge_attr={"fontname": "monospace"})
    dot.node("reset", shape="point")
    for n, d in enumerate(machine.states):
        goals = d.goals
        lines = [f"{n} · goal{'s' if len(goals) > 1 else ''} {','.join(map(str, goals))}"]
        if not minimized:
            lines.append(_valuation(inputs, d.values))
        lines.append(_valuation(outputs, d.values))
        dot.node(str(n), NL.join(lines), peripheries="2" if d.initial else "1")
    for n, d in enumerate(machine.states):
        answer = _valuation(outputs, d.values)
        if minimized:
            if d.initial_inputs:
                dot.edge("reset", str(n), f"{_inputs_text(inputs, d.initial_inputs)} / {answer}")
        elif d.initial:
            dot.edge("reset", str(n), f"{_valuation(inputs, d.values)} / {answer}")
    for u, ts in enumerate(machine.transitions):
        for t in sorted(ts, key=lambda t: t.target):
            target = machine.states[t.target].values
            if minimized:
                ins = _inputs_text(inputs, t.inputs)
            else:
                ins = _valuation(inputs, target)
            dot.edge(str(u), str(t.target), f"{ins} / {_valuation(outputs, target)}")
    return dot.source


def _summary(machine: Machine, game, inputs, outputs, group_by, max_nodes) -> str:
    minimized = machine.minimized
    available = outputs if minimized else inputs + outputs
    names = [v.name for v in available]
    states = machine.states
    valuations = {tuple(s.values[v.name] for v in outputs) for s in states}
    if group_by is None and outputs and 1 < len(valuations) <= min(SUMMARY_BOXES, max_nodes):
        by, what = outputs, "the outputs"  # what the robot does: the most telling grouping
    elif group_by is None:
        best = None
        for v in available:
            k = len({s.values[v.name] for s in states})
            if k <= max_nodes and (best is None or k > best[0]):
                best = (k, v)
        if best is None:
            raise ValueError(f"the machine has {len(states)} nodes, more than "
                             f"max_nodes={max_nodes}, and no variable groups them into at most "
                             f"{max_nodes} boxes")
        by = [best[1]]
    else:
        if group_by not in names:
            role = "an output" if minimized else "a variable"
            raise ValueError(f"cannot group by `{group_by}`: not {role} of the machine; "
                             f"choose one of: {', '.join(names)}")
        by = [game.var(group_by)]
    if len(by) == 1:
        what = _text(by[0].name)
    # a group is a tuple of values of `by`, numbered in the order of the values' domains
    index = [{x: i for i, x in enumerate(v.domain())} for v in by]
    group = [tuple(s.values[v.name] for v in by) for s in states]
    ordered = sorted(set(group), key=lambda g: [ix[x] for ix, x in zip(index, g)])
    rank = {g: i for i, g in enumerate(ordered)}
    count: dict = defaultdict(int)
    initial: dict = defaultdict(int)
    for n, d in enumerate(states):
        count[group[n]] += 1
        resets = len(d.initial_inputs) if minimized else int(d.initial)
        if resets:
            initial[group[n]] += resets
    moves: dict = defaultdict(int)
    for u, ts in enumerate(machine.transitions):
        for t in ts:
            moves[group[u], group[t.target]] += len(t.inputs) if minimized else 1
    kind = "minimised machine" if minimized else "machine"
    dot = graphviz.Digraph("strategy", comment=_stamp(game),
                           graph_attr={"rankdir": "LR",
                                       "label": f"{kind} of {len(states)} nodes, "
                                                f"grouped by {what}"},
                           node_attr={"shape": "box", "fontname": "monospace"},
                           edge_attr={"fontname": "monospace"})
    dot.node("reset", shape="point")
    for x in sorted(count, key=rank.__getitem__):
        nodes = "node" if count[x] == 1 else "nodes"
        dot.node(f"g{rank[x]}", f"{_valuation(by, dict(zip([v.name for v in by], x)))}{NL}"
                 f"{count[x]} {nodes}",
                 peripheries="2" if x in initial else "1")
    for x in sorted(initial, key=rank.__getitem__):
        k = initial[x]
        dot.edge("reset", f"g{rank[x]}", f"{k} reset" + ("" if k == 1 else "s"))
    for (x, y) in sorted(moves, key=lambda p: (rank[p[0]], rank[p[1]])):
        k = moves[x, y]
        dot.edge(f"g{rank[x]}", f"g{rank[y]}", f"{k} move" + ("" if k == 1 else "s"))
    return dot.source


def require_dot(fmt: str) -> None:
    """Raise `GraphvizNotFound` unless the Graphviz `dot` program, which renders `fmt`,
    is installed (the CLI asks before doing any work)."""
    if shutil.which("dot") is None:
        raise GraphvizNotFound(
            f"rendering {fmt} needs the Graphviz `dot` program, which is not installed "
            "(Debian/Ubuntu: apt-get install graphviz); `--emit dot` writes the DOT source "
            "without it")


def render(dot_source: str, fmt: str) -> bytes:
    """Render DOT source with the Graphviz `dot` program (svg, png or pdf)."""
    if fmt not in FORMATS:
        raise ValueError(f"cannot render to {fmt!r}; formats: {', '.join(FORMATS)}")
    require_dot(fmt)
    try:
        return graphviz.Source(dot_source).pipe(format=fmt)
    except graphviz.ExecutableNotFound as e:  # e.g. removed between the check and the call
        raise GraphvizNotFound(f"the Graphviz `dot` program could not be run: {e}") from None
    except (graphviz.CalledProcessError, subprocess.CalledProcessError) as e:
        raise ValueError(f"Graphviz `dot -T{fmt}` failed: {e}") from None
