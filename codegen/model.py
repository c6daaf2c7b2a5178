"""What the Python and C back ends share: the header stamp, the explicit tables, the
symbolic branching program.

Two forms of one controller (docs/codegen.md):

explicit  `ExplicitTables` from the reachable Mealy machine of
          `specc.synth.strategy.explicit`: per node the outputs and the
          transitions sorted by *input code* (the inputs packed into one
          integer: each input's code, `value - lo`, the enumeration index or the
          Boolean, at its bit offset, in spec order), and the initial table
          (input code -> first initial node in node order).

symbolic  `SymbolicProgram` from the strategy's BDDs, never enumerating states:
          the controller state is the current bits (x, y, memory); one BDD per
          next-output and next-memory bit over (x, y, memory, x'), one for
          "this input is allowed" (exists y', memory'. relation), and the same
          for reset over x.  The BDDs are copied into a fresh manager with a
          fixed variable order (so the code does not depend on the dynamic
          reordering of the solving manager: it is byte-identical across runs),
          simplified with CUDD's restrict against the reachable states, sifted
          once, and walked into a node table with complemented edges.

Every table is a pure function of the strategy, and the strategy a pure
function of (spec text, -D values, initial reading, seed): the generated text
carries the spec's SHA-256 and specc's version, never a time.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
from dataclasses import dataclass, field
from typing import Mapping

from specc.compiler import cudd_manager
from specc.lang.errors import SpeccUsageError
from specc.lang.quoting import printable
from specc.synth.contract import controller_schema, hidden_bits, public_inputs, value_code
from specc.synth.machine import Machine
from specc.synth.strategy import MEMORY, SymbolicStrategy, reachable

__all__ = ["Meta", "meta", "ExplicitTables", "explicit_tables", "SymbolicProgram",
           "symbolic_program", "reachable", "count_reachable", "public_outputs",
           "specc_version"]


def specc_version() -> str:
    try:
        return importlib.metadata.version("specc")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - running from a tree
        return "unknown"


@dataclass(frozen=True)
class Meta:
    """The stamp in the header of every generated file (no time in it)."""

    spec: str  # the spec's file name (its last path component)
    sha256: str  # of the spec's source text (UTF-8)
    version: str  # specc's version
    consts: tuple[tuple[str, object], ...]  # the constants after -D overrides
    init: str  # the initial-condition reading
    seed: int
    form: str  # "explicit" or "symbolic"
    size: str  # e.g. "10514 states, 57078 transitions" or "812 BDD nodes"

    def lines(self) -> list[str]:
        consts = ", ".join(f"{k}={_const(v)}" for k, v in self.consts) or "(none)"
        # every line is `printable`: one line, whatever the file name or a constant holds
        return [
            f"spec      {printable(self.spec)}",
            f"sha256    {self.sha256}",
            f"consts    {printable(consts)}",
            f"init      {self.init}",
            f"seed      {self.seed}",
            f"form      {self.form} ({self.size})",
            f"generator specc {printable(self.version)}",
        ]


def _const(v) -> str:
    return str(v).lower() if isinstance(v, bool) else str(v)


def meta(strategy: SymbolicStrategy, form: str, size: str) -> Meta:
    spec = strategy.game.spec
    name = spec.file.replace("\\", "/").rsplit("/", 1)[-1] or "<input>"
    consts = tuple((str(k), v) for k, v in spec.consts.items()
                   if isinstance(v, (bool, int, str)))
    return Meta(name, hashlib.sha256(spec.source.encode("utf-8")).hexdigest(),
                specc_version(), consts, strategy.solution.init_semantics, strategy.seed,
                form, size)


def public_outputs(schema: dict) -> list[str]:
    return [e["name"] for e in schema["outputs"]]


def _width(entry: dict) -> int:
    t = entry["type"]
    if t == "bool":
        return 1
    size = len(entry["values"]) if t == "enum" else entry["hi"] - entry["lo"] + 1
    return (size - 1).bit_length()


def _undetermined(names: list[str], bug: str) -> Exception:
    """The error for an environment variable a controller would compute but cannot.

    A controller computes the environment's monitor variables (named `__...`) instead
    of reading them, since the compiler makes each a function of the state.  One that
    is not is a spec's own variable named with that prefix: the user's to rename.  (A
    monitor of the compiler's that is not determined would be a bug of ours.)"""
    if not names:
        return ValueError(bug)  # pragma: no cover - a bug of ours
    it = "them" if len(names) > 1 else "it"
    return SpeccUsageError(
        f"the environment variable{'s' if len(names) > 1 else ''} {', '.join(names)} "
        f"{'are' if len(names) > 1 else 'is'} named like specc's monitor variables (a leading "
        f"`__`), which a controller computes instead of reading, but the spec does not "
        f"determine {it} from the state: rename {it}")


# ---- explicit ----------------------------------------------------------------------

@dataclass
class ExplicitTables:
    schema: dict
    in_offsets: list[int]  # bit offset of each input's code in the input code
    in_bits: int
    node_out: list[tuple]  # per node: the public output values
    node_internal: list[tuple]  # per node: internal values (monitors, then the goal)
    trans_start: list[int]  # node n's transitions are [trans_start[n], trans_start[n+1])
    trans_key: list[int]  # input code, increasing within a node
    trans_next: list[int]  # successor node
    init_key: list[int]  # increasing input codes
    init_node: list[int]  # the first initial node (node order) with those inputs
    dead_ends: int = 0

    @property
    def n_nodes(self) -> int:
        return len(self.node_out)

    @property
    def n_trans(self) -> int:
        return len(self.trans_key)


def explicit_tables(machine: Machine, schema: dict) -> ExplicitTables:
    """Tables of an explicit machine: from `explicit` (a state holds the inputs that
    lead to it) or from `minimize` (a transition lists the inputs that take it).
    `schema` is `machine_schema(game, machine)`."""
    ins = schema["inputs"]
    offsets, off = [], 0
    for e in ins:
        offsets.append(off)
        off += _width(e)
    outs = [e["name"] for e in schema["outputs"]]
    internal = [e["name"] for e in schema["internal"]]
    nodes = range(len(machine.states))

    def code_of(state: Mapping) -> int:
        c = 0
        for e, o in zip(ins, offsets):
            c |= value_code(e, state[e["name"]]) << o
        return c

    node_out, node_int, start, keys, succ = [], [], [0], [], []
    init: dict[int, int] = {}
    for x, n in machine.resets():  # the state reset starts in comes first
        init.setdefault(code_of(x), n)
    for n in nodes:
        data = machine.states[n]
        st = data.values
        node_out.append(tuple(st[v] for v in outs))
        node_int.append(tuple(data.goal if v == MEMORY else st[v] for v in internal))
        row: dict[int, int] = {}
        seen: dict[int, Mapping] = {}
        for x, s in sorted(machine.moves(n), key=lambda move: move[1]):
            c = code_of(x)
            if row.setdefault(c, s) != s:
                unread = [k for k in machine.inputs if x[k] != seen[c][k]]
                raise _undetermined(unread, f"state {n} has two moves on one input: the "
                                    "machine is not deterministic in the inputs a controller "
                                    "reads")
            seen.setdefault(c, x)
        for k in sorted(row):
            keys.append(k)
            succ.append(row[k])
        start.append(len(keys))
    dead = len(machine.dead_ends)
    return ExplicitTables(schema, offsets, off, node_out, node_int, start, keys, succ,
                          sorted(init), [init[k] for k in sorted(init)], dead)


# ---- symbolic ----------------------------------------------------------------------

@dataclass
class SymbolicProgram:
    """A shared branching program with complemented edges.

    An edge is `2 * node + negated`; node 0 is the constant true, so edge 0 is
    true and edge 1 false.  Node n > 0 tests `var[n]`, an index into the
    evaluation vector `cur + nxt_in`: the current bits (positions `0..n_cur-1`,
    laid out in `cur_layout`), then the next input bits (`n_cur..`, laid out in
    `in_layout`); its edges are `low[n]` (bit 0) and `high[n]` (bit 1).  The value
    of edge e is that of its node, negated if e is odd.
    """

    schema: dict
    bit_names: list[str]  # per evaluation position
    n_cur: int
    cur_layout: dict[str, tuple[int, int]]  # variable (incl. __goal) -> (position, nbits)
    in_layout: dict[str, tuple[int, int]]  # input variable -> (position, nbits) among x'
    var: list[int] = field(default_factory=list)
    low: list[int] = field(default_factory=list)
    high: list[int] = field(default_factory=list)
    allowed: int = 1  # over cur + nxt_in: the input is allowed in this state
    update: list[tuple[int, int]] = field(default_factory=list)  # (cur position, root edge)
    init_allowed: int = 1  # over the current input bits
    init_update: list[tuple[int, int]] = field(default_factory=list)  # (cur position, edge)
    reachable_states: int = 0

    @property
    def n_nodes(self) -> int:
        return len(self.var)

    @property
    def n_in(self) -> int:
        return len(self.bit_names) - self.n_cur

    def evaluate(self, edge: int, bits) -> bool:
        neg = edge & 1
        n = edge >> 1
        while n:
            edge = self.high[n] if bits[self.var[n]] else self.low[n]
            neg ^= edge & 1
            n = edge >> 1
        return not neg


def count_reachable(strategy: SymbolicStrategy, reach=None) -> int:
    """The number of states `explicit(strategy)` would enumerate, without enumerating."""
    g = strategy.game
    if reach is None:
        reach = reachable(strategy)
    return g.bdd.count(reach, g.x + g.y + strategy.mem_bits)


def _lexmin(strategy: SymbolicStrategy, u):
    """Keep, for each input assignment, the least state of `u` in the node order of
    `explicit`: by value codes, spec variables in order, then the goal.  A code's
    order is its bits' order read most significant first."""
    g = strategy.game
    b = g.bdd
    public = {v.name for v in public_inputs(g)}
    chosen = [v for v in g.variables if v.name not in public]  # outputs and monitors
    if strategy.memory.nbits:
        chosen.append(strategy.memory)
    rest = [bit for v in chosen for bit in v.bits]
    for v in chosen:
        for bit in reversed(v.bits):
            c0 = u & ~b.var(bit)
            p0 = b.exist(rest, c0)
            u = (p0 & c0) | (~p0 & u)
    return u


def _fresh_manager():
    try:
        import dd.cudd as mod
    except ImportError:  # pragma: no cover - dd without its C extension
        import dd.autoref as mod
        m = mod.BDD()
    else:  # beside the solving manager, under --memory-limit: a quarter of it
        m = cudd_manager(share=4)
    m.configure(reordering=False)
    return mod, m


def _copy(u, src_true, dst, memo):
    """Copy the BDD `u` into manager `dst` (same variable names), iteratively."""
    def reg(w):
        return ~w if w.negated else w

    stack = [reg(u)]
    while stack:
        w = stack[-1]
        if w in memo:
            stack.pop()
            continue
        if w == src_true:
            memo[w] = dst.true
            stack.pop()
            continue
        lo, hi = reg(w.low), reg(w.high)
        todo = [c for c in (lo, hi) if c not in memo]
        if todo:
            stack.extend(todo)
            continue
        lo_f = ~memo[lo] if w.low.negated else memo[lo]
        hi_f = ~memo[hi] if w.high.negated else memo[hi]
        memo[w] = dst.ite(dst.var(w.var), hi_f, lo_f)
        stack.pop()
    r = memo[reg(u)]
    return ~r if u.negated else r


def symbolic_program(strategy: SymbolicStrategy, *, sift: bool = True) -> SymbolicProgram:
    """Compile the strategy's BDDs into a `SymbolicProgram`."""
    g = strategy.game
    b = g.bdd
    mem = strategy.memory
    schema = controller_schema(g, mem if mem.nbits else None)
    cur_vars = list(g.variables) + ([mem] if mem.nbits else [])
    env_vars = public_inputs(g)
    bit_names: list[str] = []
    cur_layout: dict[str, tuple[int, int]] = {}
    for v in cur_vars:
        cur_layout[v.name] = (len(bit_names), v.nbits)
        bit_names += v.bits
    n_cur = len(bit_names)
    in_layout = {}
    for v in env_vars:
        in_layout[v.name] = (len(bit_names) - n_cur, v.nbits)
        bit_names += v.next_bits
    pos = {n: i for i, n in enumerate(bit_names)}

    rel = strategy.relation
    public = {v.name for v in public_inputs(g)}
    hid_next = hidden_bits(g)[1]
    # computed next bits, in cur order: env monitors, outputs (and sys monitors), memory
    computed = [v for v in cur_vars if v.name not in public]
    ynext = [nb for v in computed for nb in v.next_bits]
    reach = reachable(strategy)
    allowed = b.exist(ynext, rel)
    nexts = []  # (cur position of the bit, BDD of its next value)
    for v in computed:
        for bit, nb in zip(v.bits, v.next_bits):
            nexts.append((pos[bit], b.exist(ynext, rel & b.var(nb))))
            if nb in hid_next:
                # an env monitor's next value must be a function of the state and the inputs
                other = b.exist(ynext, rel & ~b.var(nb))
                if (nexts[-1][1] & other & reach) != b.false:
                    raise _undetermined([v.name], f"the environment monitor bit {bit} is not "
                                        "determined by the state and the inputs")
    rest = [bit for v in computed for bit in v.bits]
    init = _lexmin(strategy, strategy.init)
    init_allowed = b.exist(rest, init)
    inits = []
    for v in computed:
        for bit in v.bits:
            inits.append((pos[bit], b.exist(rest, init & b.var(bit))))

    # a fresh manager, a fixed order: memory, then each variable's bits with their
    # next copies interleaved (inputs) -- the solving manager's order is history
    order = list(mem.bits)
    for v in g.variables:
        for c, n in zip(v.bits, v.next_bits):
            order += [c, n]
    # the spec's own constraints: small in any order, they steer the first sifting
    guide = [g.env_init, g.sys_init] + list(g.env_safety) + list(g.sys_safety) + \
        [u for _n, u in g.env_justice] + [u for _n, u in g.sys_justice]
    prog = SymbolicProgram(schema, bit_names, n_cur, cur_layout, in_layout)
    prog.reachable_states = count_reachable(strategy, reach)
    roots = [reach, allowed] + [f for _p, f in nexts] + [init_allowed] + [f for _p, f in inits]
    edges = _compile(roots, guide, b.true, order, pos, prog, len(nexts), sift=sift)
    prog.allowed = edges[0]
    prog.update = [(p, e) for (p, _f), e in zip(nexts, edges[1:1 + len(nexts)])]
    prog.init_allowed = edges[1 + len(nexts)]
    prog.init_update = [(p, e) for (p, _f), e in zip(inits, edges[2 + len(nexts):])]
    return prog


def _compile(roots, guide, src_true, order, pos, prog, n_next, *, sift: bool) -> list[int]:
    """Copy `roots` (reach, allowed, nexts..., init_allowed, inits...) into a fresh
    manager, simplify, sift, and walk them into `prog`; the edges of the final roots.

    The fresh manager starts in the fixed `order`; before the roots, the `guide`
    BDDs (the spec's constraints, each small in any order) are copied and sifted, then
    the first two roots, and sifted again, so that the roots are built in an order that
    suits them (in the fixed order they can be exponentially larger: arrays of clients,
    say).  Copies run with reordering off and CUDD sifts only live nodes, so every step
    is a function of the BDDs' meaning, never of the solving manager's current order."""
    mod, m = _fresh_manager()
    m.declare(*order)
    memo: dict = {}
    funcs: list = []
    try:
        if sift and hasattr(mod, "reorder"):
            # stage 1: the constraints; stage 2: the reachable states and the allowed
            # inputs (they place the memory, which no constraint reads); then the rest
            for stage in (guide, roots[:2]):
                funcs += [_copy(u, src_true, m, memo) for u in stage]
                memo.clear()
                mod.reorder(m)
                m.configure(reordering=False)
                if stage is guide:
                    funcs.clear()
        funcs = [_copy(u, src_true, m, memo) for u in roots]
        memo.clear()
        reach, allowed = funcs[0], funcs[1]
        nexts = funcs[2:2 + n_next]
        init_allowed = funcs[2 + n_next]
        inits = funcs[3 + n_next:]
        restrict = getattr(mod, "restrict", None)
        if restrict is not None:
            # only reachable states and allowed inputs ever reach a root: simplify against them
            care = allowed & reach
            if reach != m.false:
                allowed = restrict(allowed, reach)
            if care != m.false:
                nexts = [restrict(f, care) for f in nexts]
            if init_allowed != m.false:
                inits = [restrict(f, init_allowed) for f in inits]
            del care
        funcs = [allowed] + nexts + [init_allowed] + inits
        del reach, allowed, nexts, init_allowed, inits
        if sift and hasattr(mod, "reorder"):
            mod.reorder(m)
            m.configure(reordering=False)
        return _walk(funcs, m, pos, prog)
    finally:
        # drop every node before the manager (CUDD checks that none is referenced)
        memo.clear()
        funcs.clear()


def _walk(roots, m, pos, prog: SymbolicProgram) -> list[int]:
    """Number the nodes reachable from `roots` (children first, low before high)."""
    prog.var, prog.low, prog.high = [0], [0], [0]  # node 0: the constant true
    ids: dict = {}

    def reg(w):
        return ~w if w.negated else w

    def edge(w) -> int:
        r = reg(w)
        n = 0 if r == m.true else ids[r]
        return 2 * n + (1 if w.negated else 0)

    for root in roots:
        stack = [reg(root)]
        while stack:
            w = stack[-1]
            if w == m.true or w in ids:
                stack.pop()
                continue
            todo = [c for c in (reg(w.low), reg(w.high)) if c != m.true and c not in ids]
            if todo:
                stack.extend(reversed(todo))
                continue
            ids[w] = len(prog.var)
            prog.var.append(pos[w.var])
            prog.low.append(edge(w.low))
            prog.high.append(edge(w.high))
            stack.pop()
    return [edge(r) for r in roots]
