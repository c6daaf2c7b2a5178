"""What the verifier reports, and the small BDD helpers its two halves share.

`synth/verify.py` (the symbolic closed loop, and `check`, the build's gate) and
`synth/verify_explicit.py` (explicit Mealy machines) both produce these:
`CheckResult`s with `Counterexample`s in spec names, gathered into a
`Verification`; a failure raises `VerificationError`.  The checks themselves
and what they mean are described in `verify.py`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from specc.compiler import Game, Variable

from .initial import InitSemantics

__all__ = ["CHECKS", "NODE", "MEMORY", "Counterexample", "CheckResult", "Verification",
           "VerificationError"]

CHECKS = ("wellformed", "initial", "moves", "safety", "fairness")
NODE = "__node"  # key of the machine's state id in explicit counterexample states
MEMORY = "__goal"  # key of the goal label (a machine state's `goal`) in them


# ---- results ----------------------------------------------------------------------

def _show(values: dict) -> str:
    def val(v):
        return str(v).lower() if isinstance(v, bool) else str(v)
    return "{" + ", ".join(f"{k}={val(v)}" for k, v in values.items()) + "}"


@dataclass
class Counterexample:
    """A concrete witness of a failed check, in spec variable names.

    `trace` is a play of the closed loop from an initial state: each entry maps
    every spec variable to its value (None for a code outside the variable's
    range) plus the memory (`__goal` for a symbolic strategy, `__node` for an
    explicit machine).  For `safety` the last step of the trace breaks a
    guarantee; for `moves` the last state has no answer to `inputs`; for
    `fairness` the trace is a lasso: after the last state the play returns to
    `trace[loop]` and repeats, and `goal` names the sys goal it never meets.
    """

    message: str
    trace: list[dict] = field(default_factory=list)
    loop: int | None = None
    inputs: dict | None = None
    goal: str | None = None

    def render(self) -> str:
        lines = [self.message]
        for k, s in enumerate(self.trace):
            mark = "  loop ->" if self.loop == k else "        "
            lines.append(f"{mark} {k:3}: {_show(s)}")
        if self.loop is not None:
            lines.append(f"          (then back to state {self.loop}, forever)")
        if self.inputs is not None:
            lines.append(f"          next inputs {_show(self.inputs)}: no move")
        return "\n".join(lines)


@dataclass
class CheckResult:
    name: str  # one of CHECKS
    passed: bool
    counterexample: Counterexample | None = None
    note: str = ""


@dataclass
class Verification:
    """The outcome of every check (`CHECKS`) on one strategy or machine."""

    subject: str  # "symbolic strategy" or "explicit machine"
    init_semantics: InitSemantics
    checks: dict[str, CheckResult]
    stats: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks.values())

    @property
    def failures(self) -> list[CheckResult]:
        return [c for c in self.checks.values() if not c.passed]

    def __bool__(self) -> bool:
        return self.passed

    def summary(self) -> str:
        parts = [f"{c.name} {'ok' if c.passed else 'FAILED'}" for c in self.checks.values()]
        return f"{self.subject} ({self.init_semantics}): " + ", ".join(parts)

    def report(self) -> str:
        """A human-readable account: the summary, then each failure with its counterexample."""
        lines = [self.summary()]
        for c in self.failures:
            lines.append(f"[{c.name}] " + (c.counterexample.render() if c.counterexample
                                           else c.note))
        return "\n".join(lines)

    def raise_for_failure(self) -> "Verification":
        if not self.passed:
            raise VerificationError(self)
        return self


class VerificationError(RuntimeError):
    """A strategy failed its independent check: a bug in specc, not in the spec.

    Not a `SpeccError` (those are the user's to fix, exit status 2): the CLI
    reports it as an internal error (exit status 3).  `result` holds the full
    `Verification` with counterexamples."""

    kind = "internal error"

    def __init__(self, result: Verification):
        self.result = result
        names = ", ".join(c.name for c in result.failures)
        super().__init__(f"the synthesized {result.subject} failed verification ({names}); "
                         f"this is a bug in specc, please report it with the spec\n"
                         + result.report())

    def render(self) -> str:
        return f"{self.kind}: {self}"


# ---- helpers on the game's BDDs -----------------------------------------------------

def _names(game: Game, side: str, part: str, n: int, extra: str) -> list[str]:
    """Property names of the safety conjuncts (the last conjunct is the domain)."""
    names = [c.name for c in game.spec.part(side, part)]
    if len(names) == n - 1:
        return names + [extra]
    return [f"{side} {part} #{k}" for k in range(n)]


def _pick(b, u, bits) -> dict:
    """One assignment of `bits` that satisfies `u` (callers pass a `u` that is not false)."""
    for a in b.pick_iter(u, bits):
        return dict(a)
    raise ValueError("no assignment satisfies a false BDD")  # pragma: no cover


def _cube(b, assignment: dict):
    u = b.true
    for name, on in assignment.items():
        v = b.var(name)
        u &= v if on else ~v
    return u


def _holds(b, u, assignment: dict) -> bool:
    """The truth of `u` under a total assignment of its support."""
    if u == b.true or u == b.false:
        return u == b.true
    r = b.bdd.let(assignment, u)
    if r == b.true:
        return True
    if r == b.false:
        return False
    raise ValueError(f"the assignment leaves {sorted(b.support(r))} free")  # pragma: no cover


def _mem_value(memory: Variable | None, bits: dict, primed: bool = False):
    if memory is None or not memory.nbits:
        return 0
    names = memory.next_bits if primed else memory.bits
    return sum(1 << k for k, n in enumerate(names) if bits.get(n, False))


def _initial_coverage(game: Game, good, sem: InitSemantics, *, owner: str,
                      noun: str) -> "CheckResult | None":
    """Does `good` (over x, y: the initial states a controller offers that both
    initial conditions allow) cover the initial condition of the reading `sem`
    (`verify.py`, check `initial`)?  The failed `CheckResult`, or None.  `owner`
    and `noun` word the messages ("machine", "initial node").  The reading's
    quantifier structure (`InitSemantics`) says what covering means."""
    b = game.bdd
    te, ts = game.env_init, game.sys_init
    if sem.sys_first:
        # exists y. forall x: one choice of initial outputs serves every initial input
        if b.forall(game.x, ~te | good) & game.sys_dom == b.false:
            return CheckResult("initial", False, Counterexample(
                f"no initial outputs of the {owner} serve every initial input ({sem})"))
    elif not sem.env_universal:
        # exists x y: one initial state will do
        if good == b.false:
            return CheckResult("initial", False, Counterexample(
                f"the {owner} has no {noun.replace(' of the controller', '')} allowed by both "
                f"initial conditions ({sem})"))
    elif sem.sys_universal:
        # forall x y: every initial state both conditions allow
        miss = te & ts & ~good
        if miss != b.false:
            s = game.decode(_pick(b, miss, game.x + game.y))
            return CheckResult("initial", False, Counterexample(
                f"the initial state {_show(s)} allowed by both initial conditions is not an "
                f"{noun} ({sem})"))
    else:
        # forall x. exists y: every initial input, with some initial output
        miss = te & ~b.exist(game.y, good)
        if miss != b.false:
            x = game.decode(_pick(b, miss, game.x))
            return CheckResult("initial", False, Counterexample(
                f"initial inputs {_show(x)} allowed by the assumptions have no {noun} ({sem})"))
    return None
