"""Runtime monitors compiled from a spec: which named property a concrete step breaks.

A synthesized controller cannot break a guarantee while the environment keeps
its assumptions (the verifier proved it), but a hand-written controller can, a
plant can break an assumption, and a user wants to know *which* property and
*where* it is written.  `SpecMonitor(spec)` compiles every init, safety and
justice constraint of a classified spec (`temporal.GR1Spec`) into a Python
function (`evaluate.compile_formula`) and checks a run one state at a time:

    m = SpecMonitor(game.spec)
    events = m.start(state0)            # env init, then sys init, on the first state
    events = m.inputs(x)                # env safety on (current state, next inputs)
    events = m.outputs(y)               # sys safety on (current, next state); moves on

`state0` holds every public variable (inputs and outputs) in spec values;
`x` the next inputs, `y` the next outputs.  Each call returns `Event`s: an
`assumption` event (the environment broke its promise, thesis 3.2: the system is
released) or a `guarantee` event (a bug in the controller or the plant wiring),
with the property's name, part, source line and the step.  Values outside a
variable's declared range are reported as the property `range of NAME`.

A safety constraint that reads only current values (`always working -> !docked`)
is judged on every state as soon as it is complete: on the initial state by
`start`, on each new state by `outputs` (for an assumption too: the environment
then stepped into a state it has no legal move from, which the game counts as
its violation).  Constraints that read next values are judged on the transition.

Justice goals are tracked, not judged (no finite run breaks `G F p`): `since`
maps each goal to the number of steps since it last held, and `met` counts how
often it held.  A goal that reads next values is judged on the transition into
the current state, as the fixpoint does (`synth/gr1.py`).

Monitor variables the compiler introduced for LTL patterns (`__ev1`,
`__resp2`, ...; `temporal.py`) are not in a run: the monitor keeps them itself.
Their update `m' <-> f(current)` reads only current values, so the next value
is the one that satisfies the update constraints; the remaining constraints of
the pattern (`G (a -> p | q)` of an until) are then checked like any other.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Iterable, Mapping

from . import ir
from .evaluate import Evaluator, codes, compile_formula
from .symbols import Variable
from .temporal import Constraint, GR1Spec

__all__ = ["SpecMonitor", "Event", "PropertyInfo"]


@dataclass(frozen=True)
class PropertyInfo:
    """Where a property comes from: what a report shows about it."""

    name: str
    side: str  # "env" (an assumption) or "sys" (a guarantee)
    part: str  # "init", "safety", "justice" or "range"
    line: int = 0
    column: int = 0
    text: str = ""  # the source line, stripped
    state_only: bool = False  # a safety constraint on current values only (judged on states)

    @property
    def kind(self) -> str:
        return "assumption" if self.side == "env" else "guarantee"

    def where(self, file: str = "") -> str:
        at = f"{file}:{self.line}:{self.column}" if file else f"line {self.line}"
        return at if self.line else (file or "(no source line)")


@dataclass(frozen=True)
class Event:
    """A property broken at one step of a run (step 0 is the initial state)."""

    step: int
    prop: PropertyInfo
    detail: str = ""

    @property
    def kind(self) -> str:
        return self.prop.kind

    def as_dict(self) -> dict:
        d = {"step": self.step, "kind": self.kind, "property": self.prop.name,
             "part": self.prop.part, "line": self.prop.line}
        if self.detail:
            d["detail"] = self.detail
        return d

    def __str__(self) -> str:
        where = f" (line {self.prop.line})" if self.prop.line else ""
        extra = f": {self.detail}" if self.detail else ""
        return (f"step {self.step}: {self.kind} `{self.prop.name}`{where} "
                f"[{self.prop.part}] violated{extra}")


@dataclass
class _Check:
    info: PropertyInfo
    fn: Evaluator


@dataclass
class _MonitorVar:
    name: str
    init: list[Evaluator] = field(default_factory=list)    # over (c, {})
    update: list[Evaluator] = field(default_factory=list)  # over (c, n), reading n[name]


class SpecMonitor:
    """Checks a run of a spec's closed loop step by step (see the module docstring)."""

    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.file = spec.file
        lines = spec.source.splitlines()
        self.variables: list[Variable] = list(spec.variables)
        self.public = [v for v in self.variables if not (v.monitor or v.name.startswith("__"))]
        self.inputs_vars = [v for v in self.public if v.owner == "env"]
        self.outputs_vars = [v for v in self.public if v.owner == "sys"]
        self._hidden = [v for v in self.variables if v not in self.public]
        hidden = {v.name for v in self._hidden}

        def info(c: Constraint) -> PropertyInfo:
            text = lines[c.loc.line - 1].strip() if 0 < c.loc.line <= len(lines) else ""
            return PropertyInfo(c.name, c.side, c.part, c.loc.line, c.loc.column, text)

        self._mon = {v.name: _MonitorVar(v.name) for v in self._hidden}
        self._owners = {v.name: v.owner for v in self._hidden}
        self._checks: dict[tuple[str, str], list[_Check]] = {}
        self.goals: dict[str, list[tuple[PropertyInfo, Evaluator, bool]]] = {"env": [], "sys": []}
        for i, c in enumerate(spec.constraints):
            fn = compile_formula(c.formula, f"{c.name}#{i}")
            reads = ir.variables(c.formula)
            mine = c.monitor if c.monitor in hidden else None
            if mine and c.part == "init" and reads <= {(mine, False)}:
                self._mon[mine].init.append(fn)  # m(0) = ...
                continue
            if mine and c.part == "safety" and (mine, True) in reads:
                self._mon[mine].update.append(fn)  # m' <-> f(current)
                continue
            if c.part == "justice":
                self.goals[c.side].append((info(c), fn, any(nx for _n, nx in reads)))
                continue
            part = c.part
            what = info(c)
            if part == "safety" and not any(nx for _n, nx in reads):
                part = "state"  # reads the current state only: judged on every state
                what = dataclasses.replace(what, state_only=True)
            self._checks.setdefault((c.side, part), []).append(_Check(what, fn))
        # the properties as a user names them, for reports: each name once, in order
        self.properties: list[PropertyInfo] = []
        seen = set()
        for c in spec.constraints:
            if (c.side, c.name) not in seen:
                seen.add((c.side, c.name))
                self.properties.append(info(c))
        self.reset_counters()

    # ---- state
    def reset_counters(self) -> None:
        self.step_no = 0   # the step being checked (0: the initial state)
        self._done = 0     # transitions completed by `outputs`
        self.cur: dict | None = None   # codes of the current state (public + monitors)
        self._pending: dict | None = None  # next inputs, between `inputs` and `outputs`
        self.since = {g[0].name: 0 for side in ("env", "sys") for g in self.goals[side]}
        self.met = {k: 0 for k in self.since}
        self.events: list[Event] = []

    def _range_events(self, vars_: Iterable[Variable], values: Mapping, side: str) -> list[Event]:
        out = []
        for v in vars_:
            if v.name not in values:
                out.append(Event(self.step_no, PropertyInfo(f"range of {v.name}", side, "range"),
                                 "missing"))
                continue
            x = values[v.name]
            ok = (x in v.values) if v.kind == "enum" else (
                isinstance(x, bool) or x in (0, 1) if v.kind == "bool" else
                isinstance(x, int) and v.lo <= x <= v.hi)
            if not ok:
                out.append(Event(self.step_no, PropertyInfo(f"range of {v.name}", side, "range"),
                                 f"{v.name} = {x!r}"))
        return out

    def _run(self, side: str, part: str, c: dict, n: dict) -> list[Event]:
        return [Event(self.step_no, k.info) for k in self._checks.get((side, part), ())
                if not k.fn(c, n)]

    def _monitor_next(self, c: dict) -> dict:
        """The next values of the monitor variables (their updates read current values)."""
        out = {}
        for name, m in self._mon.items():
            for value in (False, True):
                n = {name: value}
                if all(u(c, n) for u in m.update):
                    out[name] = value
                    break
            else:  # no update constraint: a monitor with only an init (`X q`'s flag)
                out[name] = False
        return out

    def _goals(self, c: dict, n: dict | None, cur: dict) -> None:
        for side in ("env", "sys"):
            for info, fn, reads_next in self.goals[side]:
                if reads_next:
                    held = n is not None and fn(c, n)
                else:
                    held = fn(cur, {})
                if held:
                    self.since[info.name] = 0
                    self.met[info.name] += 1
                else:
                    self.since[info.name] += 1

    # ---- the run
    def start(self, state: Mapping, *, initial: bool = True) -> list[Event]:
        """Check the initial state (every public variable, spec values).

        `initial=False` restarts from a state in the middle of a run (the runtime's
        `recover` policy): the init conditions are not checked, the current-state
        safety constraints are, and the justice counters start again."""
        self.reset_counters()
        ev = self._range_events(self.inputs_vars, state, "env") + \
            self._range_events(self.outputs_vars, state, "sys")
        if ev:
            self.events += ev
            return ev
        c = codes(self.public, state)
        for name, m in self._mon.items():
            c[name] = next((v for v in (False, True) if all(f({**c, name: v}, {}) for f in m.init)),
                           False)
        ev = self._run("env", "init", c, {}) + self._run("sys", "init", c, {}) if initial else []
        ev += self._run("env", "state", c, {}) + self._run("sys", "state", c, {})
        self.cur = c
        self._goals(c, None, c)
        self.events += ev
        return ev

    def inputs(self, x: Mapping) -> list[Event]:
        """Check the environment's next inputs against its safety assumptions."""
        if self.cur is None:
            raise RuntimeError("SpecMonitor.inputs before start")
        self.step_no = self._done + 1  # several tries of inputs at one state: one step
        ev = self._range_events(self.inputs_vars, x, "env")
        if ev:
            self._pending = None
            self.events += ev
            return ev
        n = codes(self.inputs_vars, x)
        n.update({k: v for k, v in self._monitor_next(self.cur).items()
                  if self._owners[k] == "env"})
        ev = self._run("env", "safety", self.cur, n)
        self._pending = n
        self.events += ev
        return ev

    def outputs(self, y: Mapping) -> list[Event]:
        """Check the system's next outputs against its safety guarantees, then move on."""
        if self._pending is None or self.cur is None:
            raise RuntimeError("SpecMonitor.outputs without accepted inputs")
        ev = self._range_events(self.outputs_vars, y, "sys")
        if ev:
            self.events += ev
            return ev
        n = dict(self._pending)
        n.update(codes(self.outputs_vars, y))
        n.update({k: v for k, v in self._monitor_next(self.cur).items()
                  if self._owners[k] == "sys"})
        ev = self._run("sys", "safety", self.cur, n) + \
            self._run("env", "state", n, {}) + self._run("sys", "state", n, {})
        prev, self.cur, self._pending = self.cur, n, None
        self._done += 1
        self._goals(prev, n, n)
        self.events += ev
        return ev

    def would_accept(self, x: Mapping) -> bool:
        """Do the next inputs `x` keep the assumptions (no state change)?"""
        if self.cur is None or self._range_events(self.inputs_vars, x, "env"):
            return False
        n = codes(self.inputs_vars, x)
        n.update(self._monitor_next(self.cur))
        return not (self._run("env", "safety", self.cur, n) or self._run("env", "state", self.cur, {}))

    @property
    def monitor_values(self) -> dict:
        """The current values of the compiler's monitor variables."""
        return {k: self.cur[k] for k in self._mon} if self.cur else {}
