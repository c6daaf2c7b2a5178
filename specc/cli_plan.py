"""`specc plan`: the SEA planner's studies of Schlossman 2019, chapter 2.

    specc plan draco|p170 [--rigid] [--discretization zoh|thesis-code] [--backend B]
               [--max-iterations N] [--tolerance T] [--pseudo-mass KG] [--no-check]
               [--sweep] [--plot DIR] [--json]
    specc plan draco --zero-input-test [--dt S] [--horizon S] [--pseudo-mass KG]
               [--discretization ...] [--plot DIR] [--json]

Plans the robot's default task by sequential linear programming, prints the
iteration log on stderr as it runs, then V*, the iterations, the time per phase
and the dynamic-consistency check (the planned currents on the continuous
nonlinear model; a rigid plan also on the compliant actuator).  `--sweep` adds
the pseudo-mass sweep (Fig. 2.9), `--plot DIR` draws the thesis figures.
`--zero-input-test` runs the energy test of thesis 2.4.4 instead of planning.

Exit status: 0 done (for a plan: the SLP converged), 1 the SLP did not converge
within its iterations, 2 bad options, 3 internal error.  Reference: docs/cli.md,
docs/sea.md.
"""
from __future__ import annotations

import importlib
import json
import os
import sys

from specc.cli import stdout_to_stderr
from specc.lang import SpeccUsageError

__all__ = ["add_parser", "run", "ROBOTS"]

# name -> (module, factory, default discretization): Draco's published numbers need
# the author's input matrix, the P170 model is ours and uses exact ZOH (sea-slp.md 3.2)
ROBOTS = {"draco": ("specc.planners.sea.draco", "draco_leg", "thesis-code"),
          "p170": ("specc.planners.sea.p170", "taurus_arm", "zoh")}
DISCRETIZATIONS = ("zoh", "thesis-code")     # specc.planners.sea.DISCRETIZATIONS
SWEEP_MASSES = (0, 20, 50, 100, 200, 300, 400, 580, 800, 1000, 1500)


def add_parser(sub, common_options, parser_class) -> None:
    from specc.cli import examples
    p = sub.add_parser("plan", help="plan an SEA robot's motion by sequential linear "
                       "programming (Draco jump, P170 arm swing; thesis chapter 2)",
                       **examples("specc plan draco",
                                  "specc plan p170 --rigid --plot figures",
                                  "specc plan draco --zero-input-test --json"))
    p._parser_class = parser_class
    p.add_argument("robot", choices=sorted(ROBOTS), metavar="ROBOT",
                   help="the robot and its task: " + ", ".join(sorted(ROBOTS)))
    p.add_argument("--rigid", action="store_true",
                   help="plan for rigid actuators (no spring subsystem)")
    p.add_argument("--discretization", choices=DISCRETIZATIONS, default=None,
                   help="the input matrix: exact zero-order hold (zoh) or the author's code's "
                   "(thesis-code); default: thesis-code for draco, zoh for p170")
    p.add_argument("--backend", default="highs", metavar="B",
                   help="LP backend: highs (default), highs-pass, cvxpy, cvxpy-rebuild")
    p.add_argument("--max-iterations", type=int, default=None, metavar="N",
                   help="SLP iterations at most (default: the task's, 40 for draco)")
    p.add_argument("--tolerance", type=float, default=None, metavar="T",
                   help="convergence tolerance on ||X_j - X_j-1||_2 (default 0.001)")
    p.add_argument("--pseudo-mass", type=float, default=None, metavar="KG",
                   help="override the actuators' pseudo-mass M_p (draco: 580 kg)")
    p.add_argument("--no-check", dest="check", action="store_false",
                   help="skip the dynamic-consistency simulation")
    p.add_argument("--sweep", action="store_true",
                   help="also sweep the pseudo-mass: spring-mode frequency of A1 vs M_p "
                   "against the continuous system (Fig. 2.9)")
    p.add_argument("--zero-input-test", action="store_true",
                   help="instead of planning: release the robot with the motors off and book "
                   "its energy (thesis 2.4.4)")
    p.add_argument("--dt", type=float, default=None, metavar="S",
                   help="--zero-input-test: time step (default 0.0095 s; the thesis also "
                   "uses 1e-4)")
    p.add_argument("--horizon", type=float, default=0.5986, metavar="S",
                   help="--zero-input-test: duration of the release (default 0.5986 s)")
    p.add_argument("--plot", default=None, metavar="DIR",
                   help="write the thesis figures (PNG) into DIR")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


# ---- helpers ----------------------------------------------------------------------------
def _robot(name: str, pseudo_mass: float | None):
    module, factory, default_disc = ROBOTS[name]
    try:
        mod = importlib.import_module(module)
    except ImportError:
        raise SpeccUsageError(f"the {name} robot is not part of this build of specc") from None
    robot = getattr(mod, factory)()
    if pseudo_mass is not None:
        from specc.planners.sea.studies import with_pseudo_mass
        robot = with_pseudo_mass(robot, pseudo_mass)
    return robot, default_disc


def _validate(args) -> None:
    if args.max_iterations is not None and args.max_iterations < 1:
        raise SpeccUsageError("--max-iterations must be at least 1")
    if args.tolerance is not None and not args.tolerance > 0:
        raise SpeccUsageError("--tolerance must be positive")
    if args.pseudo_mass is not None and not args.pseudo_mass >= 0:
        raise SpeccUsageError("--pseudo-mass must be >= 0 kg")
    if args.dt is not None and not args.dt > 0:
        raise SpeccUsageError("--dt must be positive")
    if not args.horizon > 0:
        raise SpeccUsageError("--horizon must be positive")
    if args.zero_input_test:
        bad = [o for o, v in (("--rigid", args.rigid), ("--sweep", args.sweep),
                              ("--max-iterations", args.max_iterations is not None))
               if v]
        if bad:
            raise SpeccUsageError(f"--zero-input-test releases the compliant robot without a "
                                  f"plan: it does not take {', '.join(bad)}")
        if args.robot != "draco":
            raise SpeccUsageError("--zero-input-test is defined for draco (thesis 2.4.4)")
    elif args.dt is not None:
        raise SpeccUsageError("--dt goes with --zero-input-test (a plan uses its task's time step)")
    if args.plot is not None:
        if os.path.exists(args.plot) and not os.path.isdir(args.plot):
            raise SpeccUsageError(f"--plot {args.plot}: not a directory")
        try:
            os.makedirs(args.plot, exist_ok=True)
        except OSError as e:
            raise SpeccUsageError(f"--plot {args.plot}: {e.strerror or e}") from None
    from specc.planners.sea.lp import LP_BACKENDS
    if args.backend not in LP_BACKENDS:
        raise SpeccUsageError(f"--backend {args.backend!r}: use one of {', '.join(LP_BACKENDS)}")


def _progress(quiet: bool):
    def show(rec) -> None:
        if quiet:
            return
        mark = "" if rec.accepted else "  (LP failed: linearisation point moved back)"
        sys.stderr.write(f"  iter {rec.iteration:3d}  {rec.status:<10} error {rec.error:10.3e}  "
                         f"V* {rec.v_star:9.5f}  linearize {rec.t_linearize:6.3f} s  "
                         f"LP {rec.t_update + rec.t_solve:6.3f} s{mark}\n")
        sys.stderr.flush()
    return show


def _round(v):
    if isinstance(v, float):
        return float(f"{v:.6g}")
    if isinstance(v, dict):
        return {k: _round(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_round(x) for x in v]
    return v


# ---- the command --------------------------------------------------------------------
def run(args) -> int:
    _validate(args)
    robot, default_disc = _robot(args.robot, args.pseudo_mass)
    disc = args.discretization or default_disc
    if args.zero_input_test:
        return _zero_input(args, robot, disc)
    from specc.planners.sea.simulate import consistency_reports
    from specc.planners.sea.slp import plan

    quiet = args.json
    if not quiet:
        kind = "rigid" if args.rigid else "compliant"
        sys.stderr.write(f"planning {robot.name} ({kind}, {disc}, LP backend {args.backend})\n")
    with stdout_to_stderr():
        result = plan(robot, rigid=args.rigid, discretization=disc, backend=args.backend,
                      max_iterations=args.max_iterations, tolerance=args.tolerance,
                      callback=_progress(quiet))
        reports = consistency_reports(result) if args.check else []
        sweep = _sweep(robot, result, disc, quiet) if args.sweep or args.plot else None
        figures = _figures(args, robot, result, reports, sweep, disc) if args.plot else []
    out = _summary(result, reports, sweep if args.sweep else None, figures)
    if args.json:
        print(json.dumps(_round(out), sort_keys=True))
    else:
        _print_plan(out)
    return 0 if result.converged else 1


def _sweep(robot, result, disc, quiet):
    """Fig. 2.9 along the compliant optimum (a rigid plan's states are not enough)."""
    from specc.planners.sea.slp import plan
    from specc.planners.sea.studies import pseudo_mass_sweep
    X = result.x if not result.model.rigid else plan(robot, discretization=disc).x
    return pseudo_mass_sweep(robot, X, masses=SWEEP_MASSES, dt=result.task.dt,
                             discretization=disc)


def _figures(args, robot, result, reports, sweep, disc) -> list[str]:
    from specc.planners.sea import plots
    from specc.planners.sea.simulate import consistency_reports
    from specc.planners.sea.slp import plan
    d = args.plot
    paths = [plots.plot_convergence(result, d), plots.plot_deflection_current(result, d),
             plots.plot_z_iterations(result.z_iterates, result.task.dt, d,
                                     title=f"{robot.name} {'rigid' if result.model.rigid else 'compliant'}")]
    other = plan(robot, rigid=not result.model.rigid, discretization=disc, backend=args.backend)
    pair = sorted([result, other], key=lambda r: r.model.rigid)         # compliant first
    sims = [r for res in pair for r in (consistency_reports(res) if res is not result
                                        else reports or consistency_reports(res))]
    paths.append(plots.plot_com_velocity(pair, sims, d))
    paths.append(plots.plot_pseudo_mass(sweep, d))
    return paths


def _summary(result, reports, sweep, figures) -> dict:
    out = {"robot": result.robot.name, "compliant": not result.model.rigid,
           "discretization": result.discretization, "backend": result.backend,
           "v_star": result.v_star, "iterations": result.iterations,
           "converged": result.converged, "tolerance": result.task.tolerance,
           "time_s": result.time_total,
           "time_phases_s": {"setup": result.time_setup, **result.phase_times()},
           "pseudo_mass_kg": result.robot.actuator.pseudo_mass,
           "log": [{"iteration": r.iteration, "status": r.status, "accepted": r.accepted,
                    "error": r.error, "v_star": r.v_star,
                    "time_s": r.t_linearize + r.t_update + r.t_solve} for r in result.log],
           "consistency": [r.as_dict() for r in reports]}
    if sweep is not None:
        out["pseudo_mass_sweep"] = sweep.as_dict()
    if figures:
        out["figures"] = figures
    return out


def _print_plan(s: dict) -> None:
    kind = "compliant" if s["compliant"] else "rigid"
    print(f"robot        {s['robot']}, {kind} actuators, {s['discretization']} discretization, "
          f"M_p = {s['pseudo_mass_kg']:g} kg, LP backend {s['backend']}")
    print(f"V*           {s['v_star']:.5f} m/s")
    state = "converged" if s["converged"] else "NOT converged"
    print(f"iterations   {s['iterations']} ({state}, tolerance {s['tolerance']:g})")
    ph = s["time_phases_s"]
    print(f"time         {s['time_s']:.2f} s: setup {ph['setup']:.2f} s, linearize "
          f"{ph['linearize']:.2f} s, LP update {ph['update']:.2f} s, LP solve {ph['solve']:.2f} s")
    if s["consistency"]:
        print("consistency  the planned currents on the continuous nonlinear model "
              "(solve_ivp DOP853, rtol 1e-10):")
    for r in s["consistency"]:
        com = r["v_com_achieved"] if r["v_com_achieved"] is not None else r["v_achieved"]
        planned = r["v_com_planned"] if r["v_com_planned"] is not None else r["v_planned"]
        print(f"  {r['plan']} plan on the {r['model']} robot: final velocity {com:.5f} m/s "
              f"(planned {planned:.5f}, error {100 * r['velocity_error']:.2f} %); "
              f"z error max {1e3 * r['z_error_max']:.2f} mm, rms {1e3 * r['z_error_rms']:.2f} mm, "
              f"final {1e3 * r['z_final_error']:.2f} mm; z' error max "
              f"{r['zdot_error_max']:.4f} m/s"
              + (f"; max |delta| {1e3 * r['delta_max']:.2f} mm" if r["delta_max"] is not None else ""))
    sw = s.get("pseudo_mass_sweep")
    if sw:
        print(f"pseudo-mass  continuous spring mode {sw['continuous_frequency_rad_s']:.3f} rad/s; "
              f"A1's mode meets it at M_p = "
              + (f"{sw['crossing_kg']:.1f} kg" if sw["crossing_kg"] is not None else "(no crossing)"))
        print("  M_p (kg)   A1 (rad/s)   A_lin (rad/s)")
        for m, a, b in zip(sw["masses_kg"], sw["a1_rad_s"], sw["a_lin_rad_s"]):
            print(f"  {m:8g}   {a:10.2f}   {b:13.2f}")
    for f in s.get("figures", []):
        print(f"figure       {f}")


def _zero_input(args, robot, disc) -> int:
    from specc.planners.sea.studies import DRACO_RELEASE, zero_input_test
    dt = 0.0095 if args.dt is None else args.dt
    if args.horizon <= dt:
        raise SpeccUsageError(f"--horizon {args.horizon} must exceed the time step {dt}")
    with stdout_to_stderr():
        res = zero_input_test(robot, DRACO_RELEASE, dt=dt, horizon=args.horizon,
                              discretization=disc)
        figures = []
        if args.plot:
            from specc.planners.sea import plots
            figures = [plots.plot_z_iterations(res.z_iterates, dt, args.plot,
                                               title=f"{robot.name} zero input",
                                               name="fig2_8_zero_input_z.png"),
                       plots.plot_zero_input_energy(res, args.plot)]
    out = {"robot": robot.name, "test": "zero-input", **res.as_dict(),
           "energy_definition": "E = 1/2 q'^T M q' + sum(1/2 M_m y'^2 + 1/2 M_s delta'^2 "
                                "+ 1/2 k delta^2) + m g y_COM + dissipated; fluctuation = "
                                "(max E - min E) / E_0"}
    if figures:
        out["figures"] = figures
    if args.json:
        print(json.dumps(_round(out), sort_keys=True))
        return 0 if res.converged else 1
    print(f"robot        {robot.name}, released at theta = (pi/2, pi - 0.1) with the motors off")
    print(f"model        M_p = {res.pseudo_mass:g} kg, dT = {dt:g} s, N = {res.N}, {disc}")
    print(f"iterations   {res.iterations} ({'converged' if res.converged else 'NOT converged'}"
          f"; {res.fallbacks} linearisation point(s) moved back after leaving a linkage's range)")
    print("energy       E = kinetic of the links + 1/2 M_m y'^2 + 1/2 M_s delta'^2 + 1/2 k delta^2 "
          "(both springs) + m g y_COM (from the ankle) + energy dissipated so far; no pseudo-mass")
    print(f"             E_0 = {res.energy[0]:.3f} J; fluctuation (max E - min E)/E_0 = "
          f"{100 * res.fluctuation:.3f} %; drift E_N - E_0 = {res.energy[-1] - res.energy[0]:+.4f} J")
    print(f"continuous   fluctuation {100 * res.continuous_fluctuation:.2e} %; final theta "
          f"({res.continuous_q_final[0]:.3f}, {res.continuous_q_final[1]:.3f}) rad against the "
          f"discrete ({res.q_final[0]:.3f}, {res.q_final[1]:.3f})")
    for f in figures:
        print(f"figure       {f}")
    return 0 if res.converged else 1
