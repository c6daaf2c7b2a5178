"""The explicit Mealy machine of a strategy: `Machine`, its `State`s and `Transition`s.

`strategy.explicit` enumerates a symbolic strategy into a `Machine` and
`minimize.minimize` merges its equivalent states into another one.  Every reader
of a machine (the interpreted controller, the explicit verifier, the generated
tables, the Slugs JSON and the DOT picture) reads these typed, frozen fields;
`to_networkx` hands the structure to code that wants graph algorithms.

States are numbered 0, 1, ..., n-1, their index in `states`; `transitions[n]`
are the moves out of state n.  There are two forms (`minimized`):

explicit   a state is the (inputs, outputs, memory) the controller has just
           reached: `values` assigns every spec variable, `goal` is the memory
           (the goal pursued) and `initial` says whether a reset may land there,
           on the state's own inputs.  A transition names its target only: in u,
           on the next inputs of v, the controller answers the outputs of v.
minimised  a state is a class of equivalent states (`minimize.py`): `values`
           assigns the observed outputs only, `goals` are the goals of its
           `members` (their ids in the machine minimised), `initial_inputs` the
           reset inputs that land in it.  A transition lists the next inputs
           that take it (`inputs`); the answer is the target's outputs.  Where
           several states take the same reset inputs (`forall-forall`), `reset`
           names the one `reset(inputs)` starts in; `hidden` names the outputs
           no longer observed and `sizes` the sizes before and after.

Both record the spec file, the variables (inputs and outputs in spec order) and
the initial-condition reading `init` the strategy was solved for, which
`verify.check(machine, game=...)` checks the machine against.

`breadth_first` is the one breadth-first numbering that the builders of
machines (`minimize`, the Slugs JSON writer of `specc.codegen`) share.
"""
from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Callable, Hashable, Iterable, Mapping, NamedTuple, TypeVar

from .initial import InitSemantics

if TYPE_CHECKING:  # networkx is imported by `to_networkx` only: `specc check` never needs it
    import networkx as nx

__all__ = ["Machine", "State", "Transition", "Size", "Sizes", "Value", "Valuation", "as_machine",
           "breadth_first", "Progress", "value_order"]

Value = bool | int | str  # a spec value: a Boolean, an integer or an enumeration name
Valuation = Mapping[str, Value]  # variable name -> value
# what the builders and checkers of machines report while they run, for a progress
# line: progress(unit, done, total or None), e.g. ("transitions", 12000, 57000)
Progress = Callable[[str, int, int | None], None]


def value_order(key: tuple) -> tuple:
    """A sort key for a tuple of spec values: numbers (Booleans among them) before
    enumeration names, each in its own order (they do not compare with each other)."""
    return tuple((0, x) if isinstance(x, (bool, int)) else (1, str(x)) for x in key)


@dataclass(frozen=True)
class State:
    """One state of a `Machine` (see the module docstring for the two forms)."""

    values: Valuation  # explicit: every variable; minimised: the observed outputs
    goals: tuple[int, ...] = (0,)  # explicit: the goal (memory); minimised: the members', sorted
    initial: bool = False  # may a reset land here
    initial_inputs: tuple[Valuation, ...] = ()  # minimised: the reset inputs that land here
    members: tuple[int, ...] = ()  # minimised: the merged states of the machine minimised
    origin: int | None = None  # `verify.expand_minimized`: the minimised state unfolded

    @property
    def goal(self) -> int:
        """The goal pursued (minimised: the least of the members')."""
        return self.goals[0]


@dataclass(frozen=True)
class Transition:
    """A move to `target`; minimised: taken on each of `inputs` (explicit: on the
    target's own inputs, and `inputs` is empty)."""

    target: int
    inputs: tuple[Valuation, ...] = ()


class Size(NamedTuple):
    states: int
    transitions: int  # (state, next input) moves


class Sizes(NamedTuple):
    before: Size  # the machine minimised
    after: Size


@dataclass(frozen=True)
class Machine:
    """An explicit Mealy machine of a strategy, in either form (module docstring)."""

    spec: str  # the spec's file name, as the game has it
    init: InitSemantics | None  # the reading the strategy was solved for (None: not known)
    variables: tuple[str, ...]  # of the states' values, in spec order
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]  # minimised: the observed ones
    states: tuple[State, ...]
    transitions: tuple[tuple[Transition, ...], ...]  # per state, in order
    minimized: bool = False
    hidden: tuple[str, ...] = ()  # minimised: the outputs not observed
    reset: tuple[tuple[Valuation, int], ...] = ()  # minimised: reset inputs -> its start state
    sizes: Sizes | None = None  # minimised: before and after

    def __post_init__(self) -> None:
        n = len(self.states)
        if len(self.transitions) != n:
            raise ValueError(f"{n} states but transitions for {len(self.transitions)}")
        for u, ts in enumerate(self.transitions):
            for t in ts:
                if not 0 <= t.target < n:
                    raise ValueError(f"state {u} moves to {t.target}, which is not a state")

    # ---- reading ----------------------------------------------------------------------
    @property
    def size(self) -> Size:
        """States, and (state, next input) moves."""
        if self.minimized:
            moves = sum(len(t.inputs) for ts in self.transitions for t in ts)
        else:
            moves = sum(len(ts) for ts in self.transitions)
        return Size(len(self.states), moves)

    @cached_property
    def dead_ends(self) -> tuple[int, ...]:
        """The states without a move: where the environment has no legal move."""
        return tuple(n for n, ts in enumerate(self.transitions) if not ts)

    def successors(self, n: int) -> list[int]:
        """The targets of the moves out of state `n`, in transition order."""
        return [t.target for t in self.transitions[n]]

    def inputs_of(self, values: Valuation) -> dict[str, Value]:
        """`values` restricted to the inputs (an explicit state's own inputs)."""
        return {i: values[i] for i in self.inputs}

    def moves(self, n: int) -> list[tuple[Valuation, int]]:
        """(next inputs, target) of every move out of state `n`, in transition order."""
        if self.minimized:
            return [(x, t.target) for t in self.transitions[n] for x in t.inputs]
        return [(self.inputs_of(self.states[t.target].values), t.target)
                for t in self.transitions[n]]

    def resets(self) -> list[tuple[Valuation, int]]:
        """Every (reset inputs, initial state), each once: first the `reset` table's
        choices, then the rest in state order; so the first pair with given inputs
        names the state `reset(inputs)` starts in."""
        picked = [(x, n) for x, n in self.reset if x in self.states[n].initial_inputs]
        taken = {(self._key(x), n) for x, n in picked}
        rest = []
        for n, s in enumerate(self.states):
            if self.minimized:
                rest += [(x, n) for x in s.initial_inputs if (self._key(x), n) not in taken]
            elif s.initial:
                rest.append((self.inputs_of(s.values), n))
        return picked + rest

    def _key(self, x: Valuation) -> tuple:
        return tuple(x[i] for i in self.inputs)

    def to_networkx(self) -> nx.DiGraph:
        """The states (ids) and moves as a frozen networkx `DiGraph`, for graph algorithms."""
        return self._graph

    @cached_property
    def _graph(self) -> nx.DiGraph:
        import networkx as nx
        g = nx.DiGraph()
        g.add_nodes_from(range(len(self.states)))
        g.add_edges_from((u, t.target) for u, ts in enumerate(self.transitions) for t in ts)
        return nx.freeze(g)

    # ---- variants (a mutant in a test, a redirected move) ----------------------------
    def with_states(self, changes: Mapping[int, State]) -> Machine:
        """This machine with the states `changes` names replaced."""
        states = list(self.states)
        for n, s in changes.items():
            states[n] = s
        return dataclasses.replace(self, states=tuple(states))

    def with_transitions(self, changes: Mapping[int, Iterable[Transition]]) -> Machine:
        """This machine with the moves out of the states `changes` names replaced."""
        trans = list(self.transitions)
        for n, ts in changes.items():
            trans[n] = tuple(ts)
        return dataclasses.replace(self, transitions=tuple(trans))


def as_machine(obj: object) -> Machine:
    """`obj` if it is a strategy machine whose inputs and outputs are known, else TypeError."""
    if not isinstance(obj, Machine):
        raise TypeError(f"not a strategy machine: a {type(obj).__name__} (build it with "
                        "specc.synth.strategy.explicit)")
    if obj.variables and not obj.inputs and not obj.outputs:
        raise TypeError("not a strategy machine: its inputs and outputs are unknown (a Slugs "
                        "JSON file read without its game: from_slugs_json(text, game))")
    return obj


K = TypeVar("K", bound=Hashable)


def breadth_first(starts: Iterable[K], successors: Callable[[K], Iterable[K]]) -> dict[K, int]:
    """Number what is reachable from `starts` 0, 1, ... breadth-first: the starts in
    their order, then the successors of each numbered item in the order given."""
    number: dict[K, int] = {}
    queue: deque[K] = deque()

    def visit(k: K) -> None:
        if k not in number:
            number[k] = len(number)
            queue.append(k)

    for k in starts:
        visit(k)
    while queue:
        for k in successors(queue.popleft()):
            visit(k)
    return number
