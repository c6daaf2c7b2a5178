"""The thesis's figure of an HSR run (Schlossman 2019, Figs. 3.7-3.9): backlog and robot
position against time, obstacles and drop-off tries marked, breaks shaded.

docs/hsr-sim.md.  `plot_hsr(run, path)` takes the step records of a run (a
`RunResult`, its `records`, or the records read back from a JSONL trace) or the
`HSRSimulation` itself, and reads the plant events the simulation reported
(`backlog`, `navigate_start`/`navigate_end`, `dropoff_try`, `handover`,
`break_start`/`break_end`, `violation`) and the inputs the planner saw at each
step (`BL`, `O[j]`).  Drawn with matplotlib's Agg canvas (no display, no global
backend switch).
"""
from __future__ import annotations

from typing import Iterable

__all__ = ["plot_hsr", "hsr_series"]


def _records_and_events(run) -> tuple[list[dict], list[dict]]:
    log = getattr(run, "log", None)
    if isinstance(log, list):  # the simulation itself
        return [], list(log)
    records = getattr(run, "records", run)
    records = [r for r in records if isinstance(r, dict) and "inputs" in r]
    events = [e for r in records for e in (r.get("plant") or [])]
    return records, events


def hsr_series(run) -> dict:
    """The curves of the figure, as data: `backlog` [(t, units)], `position` [(t, RS)],
    `seen_obstacles` [(t, j)], `tries` [(t, try, success)], `deliveries` [t],
    `breaks` [(t0, t1)], `violations` [(t, name)], `decisions` [(t, BL)], and the cell's
    constants `BL_MAX`, `BL_SAFE`, `N`."""
    records, events = _records_and_events(run)
    events = sorted(events, key=lambda e: e.get("t", 0.0))
    cell = next((e for e in events if e.get("type") == "cell"), {})
    bl_max, bl_safe, n = cell.get("BL_MAX", 30), cell.get("BL_SAFE", 26), cell.get("N", 4)
    backlog, position = [], []
    if cell:
        backlog.append((0.0, cell["backlog"]))
        position.append((0.0, cell["position"]))
    elif records:
        backlog.append((records[0]["time"], records[0]["inputs"]["BL"]))
        if records[0].get("outputs"):
            position.append((records[0]["time"], records[0]["outputs"]["RS"]))
    tries, deliveries, breaks, violations = [], [], [], []
    start = None
    for e in events:
        kind, t = e.get("type"), e.get("t", 0.0)
        if kind == "backlog":
            backlog.append((t, e["backlog"]))
            if e.get("cause") == "delivery":
                deliveries.append(t)
        elif kind == "navigate_start":
            position.append((t, e["from"]))
        elif kind in ("navigate_end", "move_abandoned"):
            position.append((t, e["position"]))
        elif kind == "dropoff_try":
            tries.append((t, e["try"], e["success"]))
        elif kind == "break_start":
            start = t
        elif kind == "break_end" and start is not None:
            breaks.append((start, t))
            start = None
        elif kind == "violation":
            violations.append((t, e["assumption"], e["position"]))
    seen = [(r["time"], j) for r in records for j in range(2, n)
            if r["inputs"].get(f"O[{j}]")]
    decisions = [(r["time"], r["inputs"]["BL"]) for r in records if "BL" in r["inputs"]]
    monitor = [(r["time"], ev["property"]) for r in records for ev in (r.get("events") or [])
               if ev.get("kind") == "assumption"]
    return {"backlog": backlog, "position": position, "seen_obstacles": seen, "tries": tries,
            "deliveries": deliveries, "breaks": breaks, "violations": violations,
            "monitor": monitor, "decisions": decisions,
            "BL_MAX": bl_max, "BL_SAFE": bl_safe, "N": n}


def _steps(points: Iterable[tuple[float, float]]) -> tuple[list[float], list[float]]:
    xs: list[float] = []
    ys: list[float] = []
    for t, v in points:
        if xs:
            xs.append(t / 60.0)
            ys.append(ys[-1])
        xs.append(t / 60.0)
        ys.append(v)
    return xs, ys


def plot_hsr(run, path: str, *, title: str | None = None) -> str:
    """Draw `run` (see the module docstring) into `path` (PNG, SVG, PDF by suffix)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s = hsr_series(run)
    bl_max, bl_safe, n = s["BL_MAX"], s["BL_SAFE"], s["N"]
    fig = Figure(figsize=(13, 6.5))
    FigureCanvasAgg(fig)
    ax_bl, ax_rs = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    for ax in (ax_bl, ax_rs):
        for i, (a, b) in enumerate(s["breaks"]):
            ax.axvspan(a / 60.0, b / 60.0, color="pink", alpha=0.5,
                       label="worker on a break" if i == 0 and ax is ax_bl else None)
    xs, ys = _steps(s["backlog"])
    ax_bl.plot(xs, ys, color="tab:blue", lw=1.4, label="backlog BL")
    if s["decisions"]:
        ax_bl.plot([t / 60.0 for t, _ in s["decisions"]], [b for _, b in s["decisions"]], "o",
                   ms=2.5, color="tab:blue", alpha=0.6, label="BL seen by the planner")
    if s["deliveries"]:
        top = [b for t, b in s["backlog"] if t in set(s["deliveries"])]
        ax_bl.plot([t / 60.0 for t in s["deliveries"]], top, "^", color="tab:green", ms=6,
                   label="delivery")
    ax_bl.axhline(bl_safe, color="tab:red", ls="--", lw=1,
                  label=f"stress limit {bl_safe} ({100 * bl_safe / bl_max:.1f} %)")
    ax_bl.axhline(0, color="k", lw=0.8)
    ax_bl.set_ylim(-0.5, bl_max + 0.5)
    ax_bl.set_ylabel("backlog (units)")
    pct = ax_bl.secondary_yaxis("right", functions=(lambda u: 100.0 * u / bl_max,
                                                    lambda p: p * bl_max / 100.0))
    pct.set_ylabel("backlog (%)")
    for i, (t, _name) in enumerate(s["monitor"]):
        ax_bl.axvline(t / 60.0, color="tab:red", ls=":", lw=0.8,
                      label="monitor: assumption violated" if i == 0 else None)
    ax_bl.legend(loc="upper left", bbox_to_anchor=(1.07, 1.0), fontsize=7)
    xs = [t / 60.0 for t, _ in s["position"]]
    ax_rs.plot(xs, [p for _, p in s["position"]], color="tab:gray", lw=1.4, label="robot RS")
    if s["seen_obstacles"]:
        ax_rs.plot([t / 60.0 for t, _ in s["seen_obstacles"]], [j for _, j in s["seen_obstacles"]],
                   "x", color="k", ms=7, label="person in the way (seen at a step)")
    if s["violations"]:
        ax_rs.plot([t / 60.0 for t, _, _ in s["violations"]], [j for _, _, j in s["violations"]],
                   "x", color="tab:red", ms=9, mew=2, label="person breaking d1/d2")
    ok = [t / 60.0 for t, _, good in s["tries"] if good]
    bad = [t / 60.0 for t, _, good in s["tries"] if not good]
    if ok:
        ax_rs.plot(ok, [0] * len(ok), "o", color="tab:green", ms=6, label="drop-off try: success")
    if bad:
        ax_rs.plot(bad, [0] * len(bad), "o", mfc="none", color="tab:red", ms=8,
                   label="drop-off try: failed (35 s)")
    ax_rs.set_yticks(range(n + 1))
    ax_rs.set_yticklabels(["0 inventory"] + [str(j) for j in range(1, n)] + [f"{n} workstation"])
    ax_rs.set_ylim(-0.5, n + 0.5)
    ax_rs.set_ylabel("robot position")
    ax_rs.set_xlabel("time (min)")
    ax_rs.legend(loc="upper left", bbox_to_anchor=(1.07, 1.0), fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
