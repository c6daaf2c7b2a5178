"""Progress lines on standard error for the phases of a long command (`specc synth`).

A phase that has run for more than a second shows one line on standard error,
rewritten in place four times a second: the phase's name, the count the library
reports through its `progress` callback (`synth.machine.Progress`: unit, done,
total), and the seconds so far:

    verify machine: 12,000/57,000 transitions (3 s)

Only when standard error is a terminal: a log, a pipe or a test sees nothing,
so no output depends on timing.  The line is erased when the phase ends, and
the summary lines are printed as before.  A background thread writes the line,
so that a phase reporting no count (the fixpoint) still shows its name and time;
it only reads what the callback stored (never a BDD).
"""
from __future__ import annotations

import contextlib
import sys
import threading
import time
from typing import Callable, Iterator, TextIO

__all__ = ["Progress"]

ERASE = "\r\x1b[K"  # back to the start of the line, and clear it


class Progress:
    """Progress lines for phases (`with progress.phase("explicit") as report: ...`).

    `enabled` defaults to whether `stream` is a terminal; `delay` is how long a
    phase runs before its line appears, `period` how often it is rewritten.
    `clock` and `thread=False` let a test drive `tick` by hand."""

    def __init__(self, stream: TextIO | None = None, *, enabled: bool | None = None,
                 delay: float = 1.0, period: float = 0.25,
                 clock: Callable[[], float] = time.monotonic, thread: bool = True):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.delay, self.period, self.clock = delay, period, clock
        self._use_thread = thread
        self._lock = threading.Lock()
        self._phase: tuple[str, float] | None = None
        self._count: tuple[str, int, int | None] | None = None
        self._shown = False
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    def update(self, unit: str, done: int, total: int | None) -> None:
        """The library's callback: `done` of `total` (None: not known) `unit`s."""
        self._count = (unit, done, total)

    def line(self) -> str | None:
        """The current phase's line, or None (no phase, or not yet `delay` old)."""
        phase, count = self._phase, self._count
        if phase is None:
            return None
        name, started = phase
        elapsed = self.clock() - started
        if elapsed < self.delay:
            return None
        if count is None:
            return f"{name}: {elapsed:.0f} s"
        unit, done, total = count
        of = "" if total is None else f"/{total:,}"
        return f"{name}: {done:,}{of} {unit} ({elapsed:.0f} s)"

    def tick(self) -> None:
        """Write the current line (the thread calls this every `period` seconds)."""
        with self._lock:
            text = self.line()
            if text is None:
                return
            self.stream.write(ERASE + text)
            self.stream.flush()
            self._shown = True

    @contextlib.contextmanager
    def phase(self, name: str) -> Iterator[Callable[[str, int, int | None], None]]:
        """Run a phase named `name`; yields the callback to hand to the library."""
        if not self.enabled:
            yield self.update
            return
        with self._lock:
            self._phase, self._count = (name, self.clock()), None
        if self._use_thread and self._thread is None:
            self._thread = threading.Thread(target=self._run, name="specc-progress",
                                            daemon=True)
            self._thread.start()
        try:
            yield self.update
        finally:
            with self._lock:
                self._phase = None
                if self._shown:
                    self.stream.write(ERASE)
                    self.stream.flush()
                    self._shown = False

    def _run(self) -> None:
        while not self._stop.wait(self.period):
            self.tick()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
