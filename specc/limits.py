"""`--timeout SECONDS` and `--memory-limit SIZE` of `specc check` and `specc synth`:
the work ends with a clear message, exit status 4 (`EXIT_LIMIT`), and what was
reached when it stopped (the phase, the Z round of the fixpoint, the BDD sizes,
the time and peak memory), never a hang or the kernel's OOM kill.  docs/cli.md,
"Limits".

How each limit is enforced:

- memory: RLIMIT_AS, set for the process before any BDD manager exists, so that
  `compiler.bdd.CuddBackend` sizes CUDD's tables under it and gives CUDD a hard
  stop (`max_memory`) at half of it; past that CUDD's allocation fails cleanly
  (dd raises), as Python's does (MemoryError), and the CLI reports the limit.
- time: a periodic SIGALRM (every `TICK` s) whose handler runs in the main thread
  between bytecodes.  The fixpoint calls back into Python between BDD operations,
  so the handler runs often; when the deadline has passed it raises `Deadline`,
  a BaseException (as KeyboardInterrupt: no `except Exception` in library code
  swallows it), which the CLI turns into a `LimitReached` error.  One BDD
  operation (a reordering of a large BDD above all) may hold the thread for
  seconds: measured, at most 4.6 s on genbuf_65.  So, when specc runs as the
  program (`supervised`), the work runs in a forked child and the parent kills
  it `GRACE` past the deadline if it has not ended by itself, and reports the
  last state the child's handler sent it.
- each tick samples the state (`partial`), read from the running frames: the
  phase is the outermost stage module on the stack, the Z round the `rounds`
  counter of `synth.gr1._solve`, the BDD sizes those of the `Game` in hand.  The
  stages report nothing themselves: sampling costs them nothing.
"""
from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import sys
import time
import warnings
from dataclasses import dataclass
from types import FrameType, ModuleType
from typing import Any, Callable, Iterator

from specc.lang.errors import SpeccError, SpeccUsageError

__all__ = ["Limits", "LimitReached", "Deadline", "EXIT_LIMIT", "parse_size", "parse_seconds",
           "applied", "supervised", "partial", "traceback_frames", "state_text",
           "cudd_out_of_memory", "peak_rss", "reset_peak_rss", "size_text"]

EXIT_LIMIT = 4
TICK = 0.25     # seconds between samples (and deadline checks)
GRACE = 5.0     # seconds past the deadline before a supervising parent kills the work
MIN_MEMORY = 128 * 2**20  # below this Python and dd alone do not fit

_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


@dataclass(frozen=True)
class Limits:
    """The limits of one check or synth: seconds and bytes, None for none."""

    timeout: float | None = None
    memory: int | None = None

    def __bool__(self) -> bool:
        return self.timeout is not None or self.memory is not None


class Deadline(BaseException):
    """Raised by the timer's handler in the middle of the work (module docstring);
    `args[0]` is the state sampled then (`partial`)."""


def cudd_out_of_memory(e: BaseException) -> bool:
    """dd.cudd's answer when CUDD could not allocate a node: a ValueError for the NULL
    result (CUDD itself has printed "unable to allocate" on stderr)."""
    return isinstance(e, ValueError) and "`DdNode *node` is `NULL` pointer" in str(e)


class LimitReached(SpeccError):
    """A limit the user set was reached: exit `EXIT_LIMIT`, with what was reached."""

    code = "E068"

    def __init__(self, which: str, limits: Limits, state: dict[str, Any]):
        self.which, self.state = which, state
        if which == "timeout":
            what = f"out of time (--timeout {_seconds_text(limits.timeout or 0)})"
        else:
            what = f"out of memory (--memory-limit {size_text(limits.memory or 0)})"
        phase = state.get("phase")
        where = f" in the {phase}" if phase else ""
        super().__init__(f"{what}{where}: raise the limit or try smaller -D values",
                         code="E068", note=state_text(state))

    def to_json(self) -> dict[str, Any]:
        return {"limit": self.which, **self.state}


def parse_size(text: str) -> int:
    """`512M`, `4G`, `1.5GiB`, `2048K` -> bytes (binary units); a bare number is bytes."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([kKmMgGtT]?)(?:i?[bB])?\s*", text)
    if not m:
        raise SpeccUsageError(f"--memory-limit {text!r}: expected a size such as 512M or 4G",
                              code="E064")
    n = int(float(m.group(1)) * _UNITS[m.group(2).upper()])
    if n < MIN_MEMORY:
        raise SpeccUsageError(f"--memory-limit {text}: specc needs at least "
                              f"{size_text(MIN_MEMORY)}; give a unit, e.g. 512M", code="E064")
    return n


def parse_seconds(text: str) -> float:
    """A positive, finite number of seconds."""
    try:
        t = float(text)
    except ValueError:
        t = math.nan
    if not (t > 0 and math.isfinite(t)):
        raise SpeccUsageError(f"--timeout {text}: expected a positive number of seconds, "
                              "e.g. --timeout 60", code="E064")
    return t


def size_text(n: float) -> str:
    """Bytes as `512 MiB`, `4.0 GiB`."""
    if n >= 2**30:
        return f"{n / 2**30:.1f} GiB"
    return f"{n / 2**20:.0f} MiB"


def _seconds_text(t: float) -> str:
    return f"{t:g} s"


# ---- the state of the work, sampled from its frames ----------------------------------
# the outermost frame of one of these modules names the phase (function-specific
# entries first); `specc.cli` and `specc.synth.pipeline` only call the stages
_STAGES: tuple[tuple[str, str | None, str], ...] = (
    ("specc.synth.strategy", "explicit", "enumeration"),
    ("specc.synth.strategy", None, "extraction"),
    ("specc.synth.gr1", None, "fixpoint"),
    ("specc.synth.deadlock", None, "deadlock check"),
    ("specc.synth.vacuity", None, "vacuity check"),
    ("specc.synth.lints", None, "lints"),
    ("specc.synth.verify_explicit", None, "machine check"),
    ("specc.synth.verify", None, "verification"),
    ("specc.synth.minimize", None, "minimisation"),
    ("specc.synth.core", None, "core search"),
    ("specc.synth.counter", None, "counter search"),
    ("specc.synth.verify_counter", None, "counter check"),
    ("specc.codegen", None, "code generation"),
    ("specc.compiler", None, "compilation"),
    ("specc.lang", None, "parsing"),
)


def _stage(frame: FrameType) -> str | None:
    module = frame.f_globals.get("__name__", "")
    for prefix, function, phase in _STAGES:
        if (module == prefix or module.startswith(prefix + ".")) and \
                function in (None, frame.f_code.co_name):
            return phase
    return None


def partial(frames: list[FrameType], started: float) -> dict[str, Any]:
    """What the work had reached, from its frames (outermost first): `phase`,
    `z_round` (and `goal`, `goals`) of the innermost fixpoint, `bdd_nodes` (live)
    and `peak_bdd_nodes` of the game's manager, `elapsed_s`, `peak_rss_bytes`."""
    state: dict[str, Any] = {"phase": None, "z_round": None, "goal": None, "goals": None,
                             "bdd_nodes": None, "peak_bdd_nodes": None}
    manager = None
    for frame in frames:
        if state["phase"] is None:
            state["phase"] = _stage(frame)
        if frame.f_globals.get("__name__") == "specc.synth.gr1":
            local = frame.f_locals
            if frame.f_code.co_name == "_solve" and isinstance(local.get("rounds"), int):
                state["z_round"], state["goal"] = local["rounds"], None
            elif frame.f_code.co_name == "goal" and isinstance(local.get("j"), int):
                run = local.get("self")
                state["goal"] = local["j"] + 1
                state["goals"] = len(getattr(run, "js", ()) or ()) or None
        if manager is None:
            manager = _manager(frame)
    if manager is not None:
        with contextlib.suppress(Exception):  # sizes are a courtesy: never fail for them
            state["bdd_nodes"] = int(manager.node_count())
            stats = getattr(manager.bdd, "statistics", None)
            if stats is not None:
                with warnings.catch_warnings():  # dd's note on the unit of 'mem', unused
                    warnings.simplefilter("ignore")
                    state["peak_bdd_nodes"] = int(stats()["peak_live_nodes"])
    state["elapsed_s"] = round(time.perf_counter() - started, 3)
    state["peak_rss_bytes"] = peak_rss()
    return state


def _manager(frame: FrameType):
    """The BDD backend of a `Game` or `Pipeline` among the frame's locals, if any."""
    for value in frame.f_locals.values():
        if isinstance(value, (ModuleType, type)):  # a lazy module's __getattr__ may import
            continue
        with contextlib.suppress(Exception):
            game = getattr(value, "game", value)
            bdd = getattr(game, "bdd", None)
            if bdd is not None and hasattr(bdd, "node_count") and hasattr(bdd, "bdd"):
                return bdd
    return None


def state_text(state: dict[str, Any]) -> str:
    """The state as the `note` line of a limit's message."""
    parts = []
    if state.get("z_round"):
        goal = (f", system goal {state['goal']} of {state['goals']}"
                if state.get("goal") and state.get("goals") else "")
        parts.append(f"Z round {state['z_round']}{goal}")
    if state.get("bdd_nodes") is not None:
        peak = state.get("peak_bdd_nodes")
        parts.append(f"{state['bdd_nodes']:,} live BDD nodes"
                     + (f" (peak {peak:,})" if peak else ""))
    if state.get("elapsed_s") is not None:
        parts.append(f"after {state['elapsed_s']:.2f} s")
    if state.get("peak_rss_bytes"):
        parts.append(f"peak memory {size_text(state['peak_rss_bytes'])}")
    if state.get("killed"):
        parts.append(f"then one BDD operation ran on for {GRACE:g} s more: the work was ended")
    return "reached: " + "; ".join(parts) if parts else "reached: nothing measured yet"


def _frames(frame: FrameType | None) -> list[FrameType]:
    out = []
    while frame is not None:
        out.append(frame)
        frame = frame.f_back
    return out[::-1]


def traceback_frames(tb) -> list[FrameType]:
    """The frames of an exception's traceback, outermost first."""
    out = []
    while tb is not None:
        out.append(tb.tb_frame)
        tb = tb.tb_next
    return out


# ---- peak memory ------------------------------------------------------------------------
def peak_rss() -> int | None:
    """The process's peak resident memory in bytes (Linux: VmHWM, which
    `reset_peak_rss` resets; elsewhere ru_maxrss), None if unknown."""
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    with contextlib.suppress(ImportError, OSError):
        import resource
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return rss if sys.platform == "darwin" else rss * 1024
    return None


def reset_peak_rss() -> None:
    """Start the peak over (Linux >= 4.0: `5` to /proc/self/clear_refs), so that a
    pool's worker reports each instance's own peak; elsewhere a no-op."""
    with contextlib.suppress(OSError):
        with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
            f.write("5")


# ---- applying the limits in this process ----------------------------------------------------
class _Sampler:
    """The timer's handler: samples the state, and raises `Deadline` once past it."""

    def __init__(self, limits: Limits, started: float, report: Callable[[dict], None] | None):
        self.limits, self.started, self.report = limits, started, report
        self.deadline = None if limits.timeout is None else started + limits.timeout
        self.armed = True

    def __call__(self, signum, frame) -> None:
        if not self.armed:
            return
        if self.report is not None:
            with contextlib.suppress(Exception):
                self.report(partial(_frames(frame), self.started))
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            self.armed = False
            raise Deadline(partial(_frames(frame), self.started))


@contextlib.contextmanager
def applied(limits: Limits, *, report: Callable[[dict], None] | None = None
            ) -> Iterator[io.TextIOWrapper | None]:
    """Run the body under `limits` in this process (the main thread): RLIMIT_AS for
    the memory (restored after), the sampling timer for the time (`report` gets each
    sample).  Standard output is held back while the body runs and written when it
    ends without reaching a limit, so that a limit never leaves half a report."""
    started = time.perf_counter()
    saved_limit = None
    if limits.memory is not None:
        import resource
        saved_limit = resource.getrlimit(resource.RLIMIT_AS)
        hard = saved_limit[1]
        soft = limits.memory if hard == resource.RLIM_INFINITY else min(limits.memory, hard)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    sampler = _Sampler(limits, started, report)
    old_handler = None
    timed = limits.timeout is not None or report is not None
    if timed:
        old_handler = signal.signal(signal.SIGALRM, sampler)
        signal.setitimer(signal.ITIMER_REAL, TICK, TICK)
    real = sys.stdout
    raw = io.BytesIO()
    held = io.TextIOWrapper(raw, encoding=getattr(real, "encoding", None) or "utf-8",
                            newline="\n" if os.linesep == "\n" else None, write_through=True)
    ok = False
    try:
        with contextlib.redirect_stdout(held):
            yield held
        ok = True
    except Deadline as d:
        raise LimitReached("timeout", limits, d.args[0]) from None
    except (MemoryError, ValueError) as e:
        if limits.memory is None or not (isinstance(e, MemoryError) or cudd_out_of_memory(e)):
            raise
        state = partial(traceback_frames(e.__traceback__), started)
        raise LimitReached("memory", limits, state) from None
    finally:
        sampler.armed = False
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old_handler)
        if saved_limit is not None:
            import resource
            resource.setrlimit(resource.RLIMIT_AS, saved_limit)
        if ok:
            held.flush()
            data = raw.getvalue()
            if data:
                real.flush()
                if hasattr(real, "buffer"):
                    real.buffer.write(data)
                    real.buffer.flush()
                else:
                    real.write(data.decode(held.encoding))
                real.flush()


def supervised(work: Callable[[Callable[[dict], None] | None], int], limits: Limits,
               on_kill: Callable[[dict], int]) -> int:
    """Run `work(report)` in a forked child, which exits with its status; kill it
    `GRACE` s past the deadline if it is still running (one BDD operation that does
    not return), and then return `on_kill(last state the child reported)`.

    Only for specc as the program (`cli.main` with argv None): the child writes to
    the inherited file descriptors and leaves by `os._exit`, skipping the teardown
    of its BDDs, which can take seconds and has nothing left to do."""
    if limits.timeout is None or not hasattr(os, "fork"):
        return work(None)
    read_fd, write_fd = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child: the work, reporting each sample as one JSON line
        os.close(read_fd)
        os.set_blocking(write_fd, False)

        def report(state: dict) -> None:
            with contextlib.suppress(OSError):  # a full pipe drops a sample
                os.write(write_fd, (json.dumps(state) + "\n").encode())

        code = 3
        try:
            code = work(report)
        finally:
            with contextlib.suppress(Exception):
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(code)
    os.close(write_fd)
    os.set_blocking(read_fd, False)
    last: dict[str, Any] = {}
    pending = b""
    kill_at = time.monotonic() + limits.timeout + GRACE
    old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C: the child answers
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            pending, last = _drain(read_fd, pending, last)
            if done:
                code = os.waitstatus_to_exitcode(status)
                if code < 0:  # a signal ended the child (not ours: we had not killed it)
                    print(f"specc: internal error: the work ended by signal {-code}; this is "
                          "a bug in specc or its BDD library, please report it",
                          file=sys.stderr)
                    return 3
                return code
            if time.monotonic() >= kill_at:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                pending, last = _drain(read_fd, pending, last)
                return on_kill(last)
            time.sleep(0.02)
    finally:
        signal.signal(signal.SIGINT, old_int)
        os.close(read_fd)


def _drain(fd: int, pending: bytes, last: dict) -> tuple[bytes, dict]:
    while True:
        try:
            chunk = os.read(fd, 65536)
        except (BlockingIOError, InterruptedError):
            break
        if not chunk:
            break
        pending += chunk
    *lines, pending = pending.split(b"\n")
    for line in lines:
        with contextlib.suppress(ValueError):
            last = json.loads(line)
    return pending, last
