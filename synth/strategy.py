"""Strategy extraction: the GR(1) strategy of Piterman, Pnueli and Sa'ar as a Mealy machine.

From the iterates of the converged fixpoint round (`gr1.py`), for each system
goal j with Y-iterates Y^1 <= Y^2 <= ... and X-sets X[r][i] (computed from
Y^r, Y^0 = false), a winning state s is assigned the lexicographically least
(r, i) with s in X[r][i].  Its moves, in order of preference (Bloem et al.,
JCSS 2012, section 5):

    P1  rho_s & J^s_j & Z'            reach goal j; memory j := j + 1 (mod n)
    P2  rho_s & (Y^r)'                 move to a lower rank toward goal j
    P3  rho_s & !J^e_i & X[r][i]'     the environment withholds goal i: stay

Any of these moves is sound; among them specc prefers, first, successors from
which the environment still has a legal move (moving into a state where it has
none also wins, but only because the environment can then not keep its
promises), then P1 over P2 over P3.

Along P2/P3 moves (r, i) never increases, so a play either reaches goal j or
stays at one (r, i) with env goal i false forever (the environment then breaks
an assumption).  The memory is the index of the goal pursued.

`SymbolicStrategy` is the relation over (state, memory, next inputs, next
outputs, next memory), made deterministic by fixing next-output bits one at a
time (the preferred value of each bit comes from `seed`); `explicit` enumerates
its reachable part into a `Machine` (`machine.py`) with spec-level labels.

The explicit machine grows as states x input valuations: a spec with a dozen
free input bits has thousands of states and millions of transitions although
its BDDs are tiny.  `explicit_size` counts both on the BDDs without enumerating
anything, and `explicit` refuses (`MachineTooLarge`, a usage error) to build a
machine of more than `EXPLICIT_LIMIT` transitions before it starts.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field

from specc.compiler import Game, Variable
from specc.compiler.bdd import Node
from specc.lang.errors import SpeccUsageError

from .gr1 import Solution, sifting, solve
from .initial import DEFAULT_INIT, InitSemantics
from .machine import Machine, Progress, Size, State, Transition

__all__ = ["SymbolicStrategy", "extract", "memory_variable", "explicit", "explicit_size", "reachable", "MEMORY",
           "EXPLICIT_LIMIT", "MachineTooLarge", "amount"]

MEMORY = "__goal"
# the most transitions `explicit` enumerates: about 0.5 GB and half a minute of
# enumeration, minimisation and verification on a laptop (a Python object per move)
EXPLICIT_LIMIT = 1_000_000


@dataclass
class SymbolicStrategy:
    game: Game
    solution: Solution
    memory: Variable  # the goal counter 0..n-1 (0 bits when n = 1)
    relation: Node  # BDD over x, y, mem, x', y', mem': deterministic in (y', mem')
    init: Node  # BDD over x, y, mem: the controller's initial states
    seed: int = 0
    stats: dict = field(default_factory=dict)

    @property
    def mem_bits(self) -> list[str]:
        return self.memory.bits

    @property
    def mem_next_bits(self) -> list[str]:
        return self.memory.next_bits

    def successors(self, state_bits: dict[str, bool]):
        """The BDD over (x', y', mem') of the moves from a (state, memory) assignment."""
        return self.game.bdd.bdd.let(state_bits, self.relation)


def memory_variable(game: Game, name: str, owner: str, count: int) -> Variable:
    """A strategy's memory `name`, a counter 0..count-1 (0 bits when count is 1), declared
    in `game`'s manager with each current bit next to its primed copy (as the game's
    own variables: `compiler.game.build_game`)."""
    mem = Variable(name, owner, "int", 0, count - 1, monitor=True)
    order = []
    for cur, nxt in zip(mem.bits, mem.next_bits):
        order += [cur, nxt]
    if order:
        game.bdd.declare(order)
    return mem


def reachable(strategy: SymbolicStrategy):
    """The BDD over (x, y, memory) of the closed loop's reachable states."""
    g = strategy.game
    b = g.bdd
    cur = g.x + g.y + strategy.mem_bits
    nxt = g.xp + g.yp + strategy.mem_next_bits
    back = dict(zip(nxt, cur))
    reach = strategy.init
    frontier = reach
    while frontier != b.false:
        img = b.rename(b.and_exists(frontier, strategy.relation, cur), back)
        frontier = img & ~reach
        reach |= img
    return reach


def amount(n: int) -> str:
    """A count for people: 33,554,432; beyond 10^15 as a power of ten."""
    if n >= 2 ** 1024:
        return "more than 10^308"
    if n >= 10 ** 15:
        return f"about 10^{len(str(n)) - 1}"
    return f"{n:,}"


class MachineTooLarge(SpeccUsageError):
    """The explicit machine of a strategy would be larger than the caller affords.

    `size` is the machine it would be (`explicit_size`), `limit` the transitions
    allowed.  The message says how large and what to do instead."""

    code = "E063"

    def __init__(self, size: Size, limit: int, hint: str | None = None):
        self.size, self.limit = size, limit
        if hint is None:
            hint = ("use the symbolic form (--form symbolic), which does not enumerate "
                    "the states")
        super().__init__(f"the explicit machine would have {amount(size.states)} states and "
                         f"{amount(size.transitions)} transitions, more than the "
                         f"{amount(limit)} transitions specc enumerates; {hint}")


def explicit_size(strategy: SymbolicStrategy, reach: Node | None = None) -> Size:
    """The size `explicit(strategy)` has, counted on the BDDs (nothing is enumerated).

    States: the reachable (x, y, memory); transitions: the reachable (state, next
    state) pairs of the relation, one per state and legal next input with an
    answer.  Exact: these are the sets `explicit` enumerates.  A count beyond
    what CUDD's double holds is `2^1024` (more than any limit).  Kept in
    `strategy.stats["explicit_size"]`: choosing a form and building it count once."""
    known = strategy.stats.get("explicit_size")
    if known is not None:
        return known
    g = strategy.game
    b = g.bdd
    if reach is None:
        reach = reachable(strategy)
    cur = g.x + g.y + strategy.mem_bits
    nxt = g.xp + g.yp + strategy.mem_next_bits

    def count(u, bits) -> int:
        try:
            return b.count(u, bits)
        except OverflowError:
            return 2 ** 1024
    size = strategy.stats["explicit_size"] = Size(count(reach, cur),
                                                  count(reach & strategy.relation, cur + nxt))
    return size


def _mem_value(game: Game, mem: Variable, j: int, primed: bool):
    u = game.bdd.true
    for bit, on in mem.encode(j).items():
        v = game.bdd.var(bit + "'" if primed else bit)
        u &= v if on else ~v
    return u


def _first(b, options: list, quantify: list[str]):
    """For each (state, x'), the moves of the first option that has one."""
    out = b.false
    taken = b.false
    for opt in options:
        out |= opt & ~taken
        taken |= b.exist(quantify, opt)
    return out


def _determinize(game: Game, rel, bits: list[str], quantify: list[str], seed: int):
    """Keep, for every (state, memory, x'), one assignment of `bits` (in order)."""
    b = game.bdd
    rng = random.Random(seed)
    prefs = [bool(rng.getrandbits(1)) if seed else False for _ in bits]
    for bit, pref in zip(bits, prefs):
        lit = b.var(bit) if pref else ~b.var(bit)
        with_pref = rel & lit
        possible = b.exist(quantify, with_pref)
        rel = (possible & with_pref) | (~possible & rel)
    return rel


def extract(game: Game, solution: Solution | None = None, *, seed: int = 0) -> SymbolicStrategy:
    """Build the deterministic symbolic strategy of a realizable game."""
    if solution is None or solution.iterates is None or not solution.complete:
        solution = solve(game, init=solution.init_semantics if solution else DEFAULT_INIT,
                         engine=solution.engine if solution else "default",
                         early_stop=False, keep_iterates=True)
    if not solution.realizable:
        raise ValueError("the game is unrealizable: there is no strategy to extract")
    # the fixpoint's sifting here too, where the engine tightens it: extraction's time
    # is CUDD's reorderings above all (genbuf_20)
    with sifting(game, solution.engine):
        return _extract(game, solution, seed)


def _extract(game: Game, solution: Solution, seed: int) -> SymbolicStrategy:
    b = game.bdd
    it = solution.iterates
    if it is None:  # not reached: solve(keep_iterates=True) above keeps them
        raise ValueError("the solution has no iterates to extract a strategy from")
    z = solution.winning
    n = len(game.sys_justice)
    mem = memory_variable(game, MEMORY, "sys", n)
    rho_s = game.rho_sys
    rho_e = game.rho_env
    je = [u for _n, u in game.env_justice]
    js = [u for _n, u in game.sys_justice]
    zp = game.prime(z)
    yp, xp = game.yp, game.xp
    # prefer successors from which the environment can still move: a move into a
    # state where the environment has none wins too (it breaks its assumptions), but
    # a controller that provokes that is useless on a robot
    live = game.prime(b.exist(xp, rho_e))
    mem_next = mem.next_bits
    rel = b.false
    for j in range(n):
        stay = _mem_value(game, mem, j, True)
        p1 = rho_s & js[j] & zp & _mem_value(game, mem, (j + 1) % n, True)
        covered = b.false
        for r, xs_r in enumerate(it.x[j]):
            lower = game.prime(it.y[j][r - 1]) if r > 0 else b.false
            for i, x in enumerate(xs_r):
                new = x & ~covered
                covered |= x
                if new == b.false:
                    continue
                p2 = rho_s & lower & stay
                p3 = rho_s & ~je[i] & game.prime(x) & stay
                options = [p1 & live, p2 & live, p3 & live, p1, p2, p3]
                rel |= _mem_value(game, mem, j, False) & new & _first(b, options, yp + mem_next)
        # states of Z in no X-set cannot occur (Z is the union of the X-sets at the fixpoint)
    rel &= rho_e
    rel = _determinize(game, rel, yp, yp + mem.next_bits, seed)
    init = _initial_states(game, solution, mem, seed)
    return SymbolicStrategy(game, solution, mem, rel, init, seed)


def _initial_states(game: Game, solution: Solution, mem: Variable, seed: int):
    """The controller's initial (x, y, mem = 0), per the initial-condition reading.

    The variables the reading quantifies existentially are the controller's to
    choose, and it chooses one value of them (the first in bit order, or `seed`'s);
    the universal ones it must accept in every value the conditions allow."""
    b = game.bdd
    sem = solution.init_semantics
    z = solution.winning
    te, ts = game.env_init, game.sys_init
    start = _mem_value(game, mem, 0, False)
    if sem.sys_first:
        # exists y. forall x: one initial output that serves every initial input
        ok = b.forall(game.x, ~te | (ts & z)) & game.sys_dom
        one = _determinize(game, ok, game.y, game.y, seed)
        return te & one & start
    # forall-exists: every initial input, one output per input; forall-forall: every
    # initial state; exists-exists: one state
    chosen = ([] if sem.env_universal else game.x) + ([] if sem.sys_universal else game.y)
    cand = te & ts & z
    return _determinize(game, cand, chosen, chosen, seed) & start


def explicit(strategy: SymbolicStrategy, *, limit: int | None = None,
             budget: int | None = EXPLICIT_LIMIT, progress: Progress | None = None) -> Machine:
    """Enumerate the reachable Mealy machine (the explicit form of `machine.py`).

    `budget`: the most transitions to enumerate (None: no limit); a larger
    machine raises `MachineTooLarge` before anything is enumerated.  `limit`
    (states) raises OverflowError once more states have been found.  `progress`
    is told ("states", states expanded, reachable states) every few hundred states.

    States are numbered 0, 1, ... in breadth-first order from the initial states
    (sorted by their values, so numbering is deterministic); each holds every
    spec variable's value (`values`: inputs and outputs), its goal (the memory)
    and whether it is initial.  A transition u -> v means: in u, on the next
    inputs of v, the controller outputs the outputs of v.  States without a move
    (`dead_ends`) are those where the environment has no legal move.  The
    machine records the reading the strategy was solved for (`init`).
    """
    game = strategy.game
    b = game.bdd
    total = None
    if budget is not None or progress is not None:
        size = explicit_size(strategy)
        if budget is not None and size.transitions > budget:
            raise MachineTooLarge(size, budget)
        total = size.states
    mem = strategy.memory
    cur_bits = game.x + game.y + mem.bits
    nxt_bits = game.xp + game.yp + mem.next_bits
    to_cur = {n: c for c, n in zip(cur_bits, nxt_bits)}
    ids: dict[tuple, int] = {}
    queue: list[tuple[int, dict]] = []
    found: list[list] = []  # per state: [values, goal, initial], frozen into `State`s below
    trans: list[tuple[Transition, ...]] = []

    # sorting by the bits of each variable, most significant first, in declaration
    # order sorts by value codes: deterministic, and cheap (no decoding per move)
    order = [bit for v in game.variables for bit in reversed(v.bits)] + list(reversed(mem.bits))

    def decoded(bits: dict) -> tuple:
        return tuple(bits[k] for k in order), bits

    def node(item: tuple, initial: bool) -> int:
        key, bits = item
        nid = ids.get(key)
        if nid is None:
            nid = len(ids)
            ids[key] = nid
            goal = mem.decode(bits) if mem.nbits else 0
            found.append([game.decode(bits), goal, initial])
            queue.append((nid, bits))
        elif initial:
            found[nid][2] = True
        return nid

    for item in sorted((decoded(dict(a)) for a in b.pick_iter(strategy.init, cur_bits)),
                       key=lambda t: t[0]):
        node(item, True)
    head = 0
    while head < len(queue):
        nid, bits = queue[head]
        head += 1
        if progress is not None and head % 256 == 0:
            progress("states", head, total)
        if limit is not None and len(ids) > limit:
            raise OverflowError(f"the strategy has more than {limit} reachable states")
        succ = strategy.successors(bits)
        moves = [decoded({to_cur[k]: v for k, v in a.items()})
                 for a in b.pick_iter(succ, nxt_bits)]
        moves.sort(key=lambda t: t[0])
        trans.append(tuple(Transition(node(item, False)) for item in moves))
    return Machine(spec=game.spec.file, init=InitSemantics.parse(strategy.solution.init_semantics),
                   variables=tuple(v.name for v in game.variables),
                   inputs=tuple(v.name for v in game.variables if v.owner == "env"),
                   outputs=tuple(v.name for v in game.variables if v.owner == "sys"),
                   states=tuple(State(values, (goal,), initial) for values, goal, initial in found),
                   transitions=tuple(trans))
