"""Run traces as JSON Lines: one header line, then one line per step.

docs/runtime.md ("Traces").  The format, so that any tool can read it:

    {"specc_trace": 1, "spec": "examples/hsr_delivery.gr1", "sha256": "...",
     "consts": {...}, "init": "forall-exists", "controller": "python", "policy": "hold",
     "plant": "hsr-sim", "plant_options": {...}, "seed": 3}
    {"step": 0, "time": 0.0, "action": "reset", "inputs": {...}, "outputs": {...},
     "memory": {...}, "goals": {"visit_inventory": 0, ...}, "events": [...], "plant": [...]}
    {"step": 1, "time": 10.0, "action": "step", ...}

`action` is `reset`, `step`, `hold` (the inputs were refused and the last
outputs kept), `recover` (the controller resumed from another winning state)
or `stop`; `events` are the monitor's verdicts of that step (`kind`
`assumption`/`guarantee`, `property`, `part`, `line`, optional `detail`);
`goals` the steps since each justice goal last held; `plant` what the plant
reported (`adapter.events()`); `memory` the controller's internal state as it
exposes it (the goal counter of the interpreted form; empty for C), which is
why traces of different controller forms agree on every field but `memory`.
Values are spec values: JSON `true`/`false`, integers, enumeration names.
"""
from __future__ import annotations

import json
from typing import IO, Iterable, Iterator

from specc import SpeccError

__all__ = ["TraceWriter", "read_trace", "TraceError", "TRACE_VERSION"]

TRACE_VERSION = 1


class TraceError(SpeccError, ValueError):
    """A trace file that cannot be read (with its line number)."""

    kind = "trace error"


class TraceWriter:
    """Writes a header and step records, one JSON object per line, flushed per step
    (a run that is interrupted keeps every step it made)."""

    def __init__(self, out: IO[str], header: dict):
        self.out = out
        self.out.write(json.dumps({"specc_trace": TRACE_VERSION, **header}, sort_keys=False) + "\n")
        self.out.flush()

    def write(self, record: dict) -> None:
        self.out.write(json.dumps(record, separators=(",", ":")) + "\n")
        self.out.flush()

    def write_all(self, records: Iterable[dict]) -> None:
        for r in records:
            self.write(r)


def read_trace(lines: Iterable[str], name: str = "<trace>") -> tuple[dict, list[dict]]:
    """(header, step records) of a trace; `TraceError` naming the line otherwise."""
    header: dict | None = None
    records: list[dict] = []
    for i, line in enumerate(_lines(lines), 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as e:
            raise TraceError(f"{name}:{i}: not JSON ({e.msg} at column {e.colno})") from None
        if not isinstance(obj, dict):
            raise TraceError(f"{name}:{i}: expected a JSON object, got {type(obj).__name__}")
        if header is None:
            if obj.get("specc_trace") != TRACE_VERSION:
                raise TraceError(f"{name}:{i}: not a specc trace (the first line must be a "
                                 f"header with \"specc_trace\": {TRACE_VERSION})")
            header = obj
            continue
        for key in ("step", "action", "inputs"):
            if key not in obj:
                raise TraceError(f"{name}:{i}: a step record needs {key!r}")
        if not isinstance(obj["inputs"], dict):
            raise TraceError(f"{name}:{i}: 'inputs' must be an object")
        records.append(obj)
    if header is None:
        raise TraceError(f"{name}: empty trace")
    return header, records


def _lines(lines: Iterable[str]) -> Iterator[str]:
    yield from lines
