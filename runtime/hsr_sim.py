"""The simulated HSR work cell as a plant adapter: continuous time in, the spec's inputs out.

docs/hsr-sim.md.  `HSRSimulation` runs the world of `hsr_world` (a worker whose
backlog drops one unit per t_d = 10 s of work, people in the corridor, the robot's
navigation, hand-over and drop-off skills) and reports it as the inputs of
`examples/hsr_delivery.gr1` (`O[j]`, `BL`, `CW`, `S`, `tries`, `bl_same`,
`human`).  Each high-level action the controller decides is decomposed into skills
in sequence, as the thesis's SMACH layer did (3.4.2):

    Go to a corridor position   navigate
    Go to the workstation       navigate, hand over (deliver `refill`, take completed work)
    Go to the Inventory Station navigate, drop-off try (fails after 35 s), back off
    stay at 0 after a failure   second drop-off try, back off
    stay anywhere else          wait

The step clock is synchronised with the worker, as on the robot ("We synchronize
the real robot's motion with the BL model", 3.3.2): a step in which she works ends
at the first completed unit after the action is done, so it holds at least one and
at most ceil((phase + action) / t_d) units; a step towards the workstation pauses
her (she deals with the robot) and ends with the hand-over.  With the default
`Timing` and the spec's V1_MAX = 2 and V2_MAX = 5 every assumption holds by
construction (checked at construction time against the constants); see
docs/hsr-sim.md for the argument, assumption by assumption.

Breaks (`parse_breaks`): the worker leaves at a step boundary, the robot waits
where it is, checks every 5 s whether she is back, and only then returns from
`tick`: the planner is not advanced during a break, as on the real robot.

Robustness mode (`violation_rate` > 0): in that fraction of steps a person breaks
an obstacle assumption on purpose, either stepping into the position the robot is
moving to (`d1_not_in_the_way`; the robot stops short of it) or staying a second
step (`d2_moves_on`).  `hold()` (the executor's hold policy) lets the clock run
one perception period; whoever broke an assumption has then been asked to move
and has left, and a robot that had stopped short completes its move.

Every random choice comes from `random.Random(seed)`: the same seed and the same
controller outputs give the same run.
"""
from __future__ import annotations

import math
import random
import re
from dataclasses import dataclass
from typing import Iterable, Mapping, TypedDict

from .hsr_world import HSRSimError, Person, Timing, Worker

__all__ = ["HSRSimulation", "Break", "parse_breaks", "make_hsr_plant", "HSRSimError",
           "Timing", "CONSTS"]

# The constants of examples/hsr_delivery.gr1 the simulation reads, with the spec's defaults.
CONSTS = {"N": 4, "RS_INIT": 1, "BL_MAX": 30, "BL_SAFE": 26, "DELTA": 15, "V1_MAX": 2,
          "V2_MAX": 5, "BL_INIT_LO": 9, "BL_INIT_HI": 26}
D1, D2 = "d1_not_in_the_way", "d2_moves_on"
_INF = math.inf


class _Metrics(TypedDict):
    """The counters behind `HSRSimulation.metrics()`, in the order it reports them."""

    deliveries: int
    delivered_units: int
    dropoffs: int
    dropoff_tries: int
    dropoff_retries: int
    collected_units: int
    people: int
    obstacles_seen: int
    violations_injected: dict[str, int]
    breaks: int
    break_s: float
    plant_holds: int
    position_mismatches: int


# ---- breaks ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Break:
    """A worker break of `duration` s, starting at the first step boundary at which the
    backlog has dropped to `at_percent` % (from above) or the clock reached `at_time` s."""

    duration: float
    at_percent: float | None = None
    at_time: float | None = None

    def __str__(self) -> str:
        when = f"{self.at_percent:g}%" if self.at_percent is not None else f"t={self.at_time:g}"
        return f"{when}:{self.duration:g}"


_SECONDS = re.compile(r"^\s*(\d+(?:\.\d*)?|\.\d+)\s*(s|min|m)?\s*$")


def _seconds(text: str, what: str, item: str) -> float:
    m = _SECONDS.match(text)
    if not m:
        raise HSRSimError(f"break {item!r}: {what} {text!r} is not a number of seconds "
                          "(e.g. 180, 180s, 3min)")
    v = float(m.group(1))
    return v * 60.0 if m.group(2) in ("m", "min") else v


def parse_breaks(text: str) -> list[Break]:
    """Parse the `--breaks` syntax: comma-separated `P%:D` (a break of D when the backlog
    first drops to P %) or `t=T:D` (at plant time T); T and D in seconds, or with a
    suffix `s`, `m`/`min`.  Example: `40%:180,t=1200:2min`."""
    out = []
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        when, sep, dur = item.rpartition(":")
        if not sep or not when:
            raise HSRSimError(f"break {item!r}: expected P%:DURATION or t=TIME:DURATION, "
                              "e.g. 40%:180 or t=600:180")
        duration = _seconds(dur, "duration", item)
        if duration <= 0:
            raise HSRSimError(f"break {item!r}: the duration must be positive")
        when = when.strip()
        if when.endswith("%"):
            try:
                pct = float(when[:-1])
            except ValueError:
                raise HSRSimError(f"break {item!r}: {when!r} is not a percentage") from None
            if not 0.0 <= pct <= 100.0:
                raise HSRSimError(f"break {item!r}: the backlog {pct:g} % is not in 0..100 %")
            out.append(Break(duration, at_percent=pct))
        elif when.startswith("t="):
            out.append(Break(duration, at_time=_seconds(when[2:], "time", item)))
        else:
            raise HSRSimError(f"break {item!r}: the start {when!r} must be a backlog "
                              "(40%) or a time (t=600)")
    return out


# ---- the adapter ------------------------------------------------------------------------
def make_hsr_plant(consts: Mapping[str, int], *, seed: int = 0, obstacle_rate: float = 0.0,
                   people_rate: float = 0.1, breaks: Iterable[Break] = (),
                   backlog_init: float | None = None, timing: Timing | None = None
                   ) -> "HSRSimulation":
    """The plant of `specc run --plant hsr-sim`: `consts` are the compiled spec's
    constants; `obstacle_rate` is the robustness rate (the fraction of steps in which a
    person breaks an obstacle assumption), `people_rate` the chance per step that a
    person steps into a free corridor position; `backlog_init` in % (default: the
    spec's lowest initial backlog, BL_INIT_LO)."""
    return HSRSimulation(consts, seed=seed, violation_rate=obstacle_rate,
                         people_rate=people_rate, breaks=breaks, backlog_init=backlog_init,
                         timing=timing)


class HSRSimulation:
    """The HSR work cell as a plant adapter (see the module docstring)."""

    def __init__(self, consts: Mapping[str, int] | None = None, *, seed: int = 0,
                 backlog_init: float | None = None, people_rate: float = 0.1,
                 violation_rate: float = 0.0, breaks: Iterable[Break] = (),
                 timing: Timing | None = None):
        c = {**CONSTS, **dict(consts or {})}
        self.consts = c
        self.n, self.bl_max, self.bl_safe = int(c["N"]), int(c["BL_MAX"]), int(c["BL_SAFE"])
        self.v1_max, self.v2_max = int(c["V1_MAX"]), int(c["V2_MAX"])
        if self.n < 3:
            raise HSRSimError(f"N = {self.n}: the work cell needs N >= 3 (a corridor 2..N-1)")
        for name, rate in (("people_rate", people_rate), ("violation_rate", violation_rate)):
            if not 0.0 <= rate <= 1.0:
                raise HSRSimError(f"{name} = {rate}: a rate must be in 0..1")
        self.timing = timing or Timing()
        self.timing.validate()
        self._check_budgets()
        if backlog_init is None:
            units = int(c["BL_INIT_LO"])
        else:
            if not 0.0 <= backlog_init <= 100.0:
                raise HSRSimError(f"initial backlog {backlog_init:g} %: not in 0..100 %")
            units = round(backlog_init * self.bl_max / 100.0)
        self.seed = seed
        self.rng = random.Random(seed)
        self.people_rate, self.violation_rate = people_rate, violation_rate
        self.breaks = list(breaks)
        self._break_fired = [False] * len(self.breaks)
        self._break_above = [b.at_percent is not None and units > self._units(b.at_percent)
                             for b in self.breaks]
        self.worker = Worker(units, self.bl_max, self.timing.t_d)
        self.clock = 0.0
        self.pos = int(c["RS_INIT"])
        self.carrying = 0
        self.people: list[Person] = []
        self._blocked: tuple[int, Person] | None = None  # (target, person) of a stopped move
        self._tries, self._s = 0, False    # what the next sense() reports
        self._ref: dict | None = None      # the inputs of the controller's current state
        self._last_sensed: dict | None = None
        self._outputs: dict | None = None
        self._working = False              # did the worker work in the last step
        self._pending: list[dict] = []
        self.log: list[dict] = []
        self.metrics_: _Metrics = {"deliveries": 0, "delivered_units": 0, "dropoffs": 0,
                         "dropoff_tries": 0, "dropoff_retries": 0, "collected_units": 0,
                         "people": 0, "obstacles_seen": 0, "violations_injected": {D1: 0, D2: 0},
                         "breaks": 0, "break_s": 0.0, "plant_holds": 0,
                         "position_mismatches": 0}
        self._bl_seen: list[int] = []
        self._emit({"type": "cell", "t": 0.0, "N": self.n, "BL_MAX": self.bl_max,
                    "BL_SAFE": self.bl_safe, "backlog": units, "position": self.pos,
                    "seed": seed})

    @classmethod
    def from_consts(cls, consts: Mapping[str, int], **kw) -> "HSRSimulation":
        return cls(consts, **kw)

    def _check_budgets(self) -> None:
        """The step durations must fit the spec's backlog bounds (docs/hsr-sim.md)."""
        t = self.timing
        worst_phase = t.t_d - math.gcd(int(t.t_d * 1000), int(t.perception * 1000)) / 1000
        travel = t.ticks_for(worst_phase, t.worst_travel())
        drop = t.ticks_for(worst_phase, t.worst_dropoff())
        if travel > self.v1_max:
            raise HSRSimError(f"a travel step can take {travel} units of work but V1_MAX = "
                              f"{self.v1_max}: shorten Timing.travel or raise V1_MAX")
        if drop > self.v2_max:
            raise HSRSimError(f"a drop-off step can take {drop} units of work but V2_MAX = "
                              f"{self.v2_max}: shorten the drop-off timing or raise V2_MAX")

    # ---- events
    def _emit(self, ev: dict) -> None:
        ev = {k: (round(v, 3) if isinstance(v, float) and math.isfinite(v) else v)
              for k, v in ev.items()}
        self._pending.append(ev)
        self.log.append(ev)

    def events(self) -> list[dict]:
        out = sorted(self._pending, key=lambda e: e["t"])
        self._pending = []
        return out

    # ---- sensing
    def _units(self, pct: float) -> int:
        return round(pct * self.bl_max / 100.0)

    def sense(self) -> dict:
        now = self.clock
        x: dict = {}
        for j in range(2, self.n):
            here = [p for p in self.people if p.position == j and p.present(now)]
            for p in here:
                if not p.seen:
                    p.seen = True
                    self.metrics_["obstacles_seen"] += 1
            x[f"O[{j}]"] = bool(here)
        bl = self.worker.backlog
        x["BL"] = bl
        x["CW"] = self.worker.completed > 0
        x["S"] = self._s
        x["tries"] = self._tries
        x["bl_same"] = self._ref is not None and bl == self._ref["BL"]
        x["human"] = "work" if bl > 0 else "wait"
        self._last_sensed = x
        self._bl_seen.append(bl)
        return dict(x)

    # ---- acting
    def _target(self, y: Mapping, src: int) -> int:
        """Where the outputs send the robot (the spec's `announce` and the moves of RS)."""
        for j in range(2, self.n + 1):
            if y.get(f"heading[{j}]"):
                return j
        if y.get("arriving"):
            return 0
        if src == 0:
            return 1 if self._ref and self._ref["S"] else 0
        return 1

    def act(self, outputs: Mapping) -> None:
        if self._last_sensed is None:
            raise HSRSimError("act() before sense(): the executor reads the inputs first")
        self._ref = dict(self._last_sensed)
        self._outputs = dict(outputs)

    def _travel(self, a: int, b: int) -> float:
        """A drawn travel time from a to b (neighbours, 0 <-> 1, or 2 -> 0; a longer way,
        only after a position mismatch, as neighbour moves in a row)."""
        t = self.timing
        if {a, b} == {0, 1}:
            return self.rng.uniform(*t.travel_out)
        if 0 in (a, b):
            return self.rng.uniform(*t.travel_direct) * max(1, max(a, b) - 1)
        return self.rng.uniform(*t.travel) * abs(a - b)

    def _resolve_position(self, y: Mapping, t0: float) -> float:
        """Before the action: finish or abandon a move stopped short by a person, or go to
        where the controller believes the robot is.  Returns the seconds this takes."""
        rs = int(y.get("RS", self.pos))
        pre = 0.0
        if self._blocked is not None:
            target, person = self._blocked
            leave = t0 + self.rng.uniform(*self.timing.ask_to_move)
            person.leave = min(person.leave, leave)
            self._blocked = None
            if rs == target:
                pre = (person.leave - t0) + 1.0
                self._emit({"type": "navigate_end", "t": t0 + pre, "position": target,
                            "resumed": True})
                self.pos = target
            else:
                self._emit({"type": "move_abandoned", "t": t0, "position": self.pos,
                            "target": target})
        if rs != self.pos:
            self.metrics_["position_mismatches"] += 1
            d = self._travel(self.pos, rs)
            self._emit({"type": "position_mismatch", "t": t0 + pre, "robot": self.pos,
                        "controller": rs})
            self._emit({"type": "navigate_start", "t": t0 + pre, "from": self.pos, "to": rs})
            pre += d
            self._emit({"type": "navigate_end", "t": t0 + pre, "position": rs})
            self.pos = rs
        return pre

    def tick(self) -> float:
        y = self._outputs
        if y is None or self._ref is None:
            raise HSRSimError("tick() before act(): the executor acts on the outputs first")
        t, n = self.timing, self.n
        t0 = self.clock
        pre = self._resolve_position(y, t0)
        src = self.pos
        target = self._target(y, src)
        to_ws = bool(y.get(f"heading[{n}]"))
        refill = int(y.get("refill", 0))
        ref = self._ref
        retry = src == 0 and target == 0 and ref["tries"] == 1 and not ref["S"]
        at = t0 + pre  # the action starts
        skills: list = []  # (kind, start, end, info)
        nav_end = at
        try_result = None  # (try number, success) of a drop-off in this step
        if target != src:
            d = self._travel(src, target)
            skills.append(("navigate", at, at + d, {"from": src, "to": target}))
            nav_end = at + d
        end = nav_end
        if target == n and src != n:  # hand-over at the workstation
            h = self.rng.uniform(*t.handover)
            skills.append(("handover", end, end + h, {"refill": refill}))
            end += h
        elif target == 0 and src != 0:  # first drop-off try
            if self.carrying > 0:
                m = self.rng.uniform(*t.manipulation)
                fails = self.rng.random() < t.dropoff_failure
                if fails or (end + m + t.backoff) - t0 > t.dropoff_timeout:
                    fail_at = max(end, t0 + t.dropoff_timeout)
                    skills.append(("dropoff_try", end, fail_at, {"try": 1, "success": False}))
                    end, try_result = fail_at, (1, False)
                else:
                    skills.append(("dropoff_try", end, end + m, {"try": 1, "success": True}))
                    skills.append(("backoff", end + m, end + m + t.backoff, {}))
                    end, try_result = end + m + t.backoff, (1, True)
            else:
                try_result = (1, True)  # nothing to put down
        elif retry:
            if self.carrying > 0:
                m = self.rng.uniform(*t.manipulation)
                skills.append(("dropoff_try", end, end + m, {"try": 2, "success": True}))
                skills.append(("backoff", end + m, end + m + t.backoff, {}))
                end += m + t.backoff
            try_result = (2, True)  # the second try succeeds (Phi_d4)
        elif target == src and to_ws:  # waiting at the workstation for the corridor
            end += t.t_d
        w = self.worker
        working = not to_ws and w.present
        if working:
            step_len = t.ticks_for(w.phase, end - t0) * t.t_d - w.phase
        else:
            step_len = max(end - t0, t.perception)
        t1 = t0 + step_len
        if working:
            self._work(t0, step_len)
        self._working = working
        # the skills, in order
        for kind, s, e, info in skills:
            if kind == "navigate":
                self._emit({"type": "navigate_start", "t": s, **info})
            elif kind == "handover":
                if refill > 0:
                    w.receive(e, refill)
                    self.metrics_["deliveries"] += 1
                    self.metrics_["delivered_units"] += refill
                    self._emit({"type": "backlog", "t": e, "backlog": w.backlog,
                                "cause": "delivery"})
                got = w.hand_over_completed()
                self.carrying += got
                self.metrics_["collected_units"] += got
                self._emit({"type": "handover", "t": e, "delivered": refill, "collected": got})
            elif kind == "dropoff_try":
                self.metrics_["dropoff_tries"] += 1
                if info["try"] == 2:
                    self.metrics_["dropoff_retries"] += 1
                units = self.carrying
                if info["success"]:
                    self.metrics_["dropoffs"] += 1
                    self.carrying = 0
                self._emit({"type": "dropoff_try", "t": e, "try": info["try"],
                            "success": info["success"], "units": units})
        if to_ws and target == src:
            got = w.hand_over_completed()  # anything she finished meanwhile (she is paused)
            self.carrying += got
            self.metrics_["collected_units"] += got
        if target == src and not skills:
            self._emit({"type": "wait", "t": t0, "position": src, "until": t1})
        # a break at the boundary
        t_end = self._maybe_break(t1)
        # people in the corridor over the whole interval
        blocked = self._people(t0, t_end, src, target, nav_end)
        if blocked is None and target != src:
            self._emit({"type": "navigate_end", "t": nav_end, "position": target})
            self.pos = target
        # the drop-off counter of the next boundary (Phi_d3, Phi_d4, reset, tries_at_rest)
        if try_result is not None and target == 0 and src != 0:
            self._tries, self._s = 1, try_result[1]
        elif src == 0 and ref["tries"] < 2 and not ref["S"]:
            self._tries = ref["tries"] + 1
            self._s = True if try_result is not None else self.carrying == 0
        elif ref["S"]:
            self._tries, self._s = 0, False
        else:
            self._tries, self._s = (ref["tries"] if self.pos == 0 else 0), False
        self.clock = t_end
        return self.clock

    def _work(self, t0: float, duration: float) -> None:
        for tu, bl in self.worker.work(t0, duration):
            self._emit({"type": "backlog", "t": tu, "backlog": bl, "cause": "work"})

    # ---- breaks
    def _maybe_break(self, t1: float) -> float:
        w = self.worker
        for i, b in enumerate(self.breaks):
            if self._break_fired[i]:
                continue
            if b.at_time is not None:
                due = t1 >= b.at_time
            else:
                due = (self._break_above[i] and b.at_percent is not None
                       and w.backlog <= self._units(b.at_percent))
            if not due:
                continue
            self._break_fired[i] = True
            per = self.timing.perception
            back = t1 + b.duration
            seen = t1 + math.ceil(b.duration / per - 1e-9) * per  # the next presence check
            self.metrics_["breaks"] += 1
            self.metrics_["break_s"] += seen - t1
            self._emit({"type": "break_start", "t": t1, "position": self.pos,
                        "backlog": w.backlog})
            self._emit({"type": "break_end", "t": seen, "returned": back})
            return seen
        for i, b in enumerate(self.breaks):
            if b.at_percent is not None and w.backlog > self._units(b.at_percent):
                self._break_above[i] = True
        return t1

    # ---- people
    def _people(self, t0: float, t_end: float, src: int, target: int,
                nav_end: float) -> Person | None:
        """People in [t0, t_end]; returns the person who stopped the robot short, if any."""
        t, rng = self.timing, self.rng
        present = [p for p in self.people if p.present(t0)]
        corridor = range(2, self.n)
        kinds = []
        if self.violation_rate and rng.random() < self.violation_rate:
            if target != src and target in corridor:
                kinds.append(D1)
            if any(not p.breaks for p in present):
                kinds.append(D2)
        kind = rng.choice(kinds) if kinds else None
        stays = rng.choice([p for p in present if not p.breaks]) if kind == D2 else None
        for p in present:  # asked to move on: gone before the next boundary (Phi_d2)
            if p is stays:
                p.leave, p.breaks = _INF, D2
                self._emit({"type": "violation", "t": t0, "assumption": D2,
                            "position": p.position})
                continue
            left = t0 + min(rng.uniform(*t.ask_to_move), 0.5 * (t_end - t0))
            if p.leave > left:
                p.leave = left
        if stays is not None:
            self.metrics_["violations_injected"][D2] += 1
        blocker = None
        if kind == D1:
            blocker = Person(target, max(t0, nav_end - 1.0), _INF, D1)
            self.metrics_["violations_injected"][D1] += 1
            self._emit({"type": "violation", "t": blocker.enter, "assumption": D1,
                        "position": target})
            self._add_person(blocker)
            self._blocked = (target, blocker)
        busy = {p.position for p in present} | {src, target}
        for j in corridor:
            if j in busy:  # Phi_d1 (the robot's target), Phi_d2 (someone was seen there)
                continue
            if self.people_rate and rng.random() < self.people_rate:
                enter = rng.uniform(t0, t_end)
                self._add_person(Person(j, enter, enter + rng.uniform(*t.dwell)))
        for p in list(self.people):
            if p.leave < t_end + 1e-9 and p.leave > t0 - 1e-9 and not p.gone:
                p.gone = True
                self._emit({"type": "obstacle_left", "t": p.leave, "position": p.position})
        self.people = [p for p in self.people if not p.gone]
        return blocker

    def _add_person(self, p: Person) -> None:
        self.people.append(p)
        self.metrics_["people"] += 1
        self._emit({"type": "obstacle_appeared", "t": p.enter, "position": p.position,
                    **({"breaks": p.breaks} if p.breaks else {})})

    # ---- waiting without a new action
    def hold(self) -> float:
        """One perception period without a new action: whoever broke an obstacle
        assumption has been asked to move and leaves; a robot stopped short of its
        target completes the move; the worker carries on."""
        t0 = self.clock
        dt = self.timing.perception
        self.metrics_["plant_holds"] += 1
        self._emit({"type": "hold", "t": t0, "position": self.pos})
        for p in self.people:
            if p.breaks and p.present(t0):
                p.leave = t0 + self.rng.uniform(*self.timing.ask_to_move)
                p.gone = True
                self._emit({"type": "obstacle_left", "t": p.leave, "position": p.position})
        if self._blocked is not None:
            target, person = self._blocked
            self._blocked = None
            self.pos = target
            self._emit({"type": "navigate_end", "t": min(person.leave + 0.5, t0 + dt),
                        "position": target, "resumed": True})
        self.people = [p for p in self.people if not p.gone]
        w = self.worker
        if self._working and w.present:
            self._work(t0, dt)
        self.clock = t0 + dt
        return self.clock

    # ---- the summary
    def metrics(self) -> dict:
        m: dict[str, object] = dict(self.metrics_)
        m["violations_injected"] = dict(self.metrics_["violations_injected"])
        if self._bl_seen:
            lo, hi = min(self._bl_seen), max(self._bl_seen)
            m.update(backlog_min=lo, backlog_max=hi,
                     backlog_min_pct=round(100.0 * lo / self.bl_max, 1),
                     backlog_max_pct=round(100.0 * hi / self.bl_max, 1))
        m["worker_idle_s"] = round(self.worker.idle_s, 3)
        m["break_s"] = round(self.metrics_["break_s"], 3)
        return m

    def close(self) -> None:
        pass
