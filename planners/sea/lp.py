"""The linear subproblem of the sequential scheme, built once (thesis (2.21), (2.23)).

Variables: X (N x nx), Phi (N x contacts), U (N-1 x p), U_abs (N-1 x p).

    minimise   -g . S x_N + alpha sum U_abs + gamma sum_{n<N} Phi
    subject to x_{n+1} = A_lin,n x_n + B_lin,n u_n + bias_n                (2.20)
               basis^T Phi_n = W_n + CJ_n (S (x_{n+1} - x_n)/dT - a_n)      (2.4.2, sea-slp.md 2.8)
               max(z_min, z_base - dz) <= S_z x_n <= min(z_max, z_base + dz)  (limits, trust region)
               |delta| <= delta_max, |ball-screw velocity| <= v_max, |u| <= u_max
               x_1 = x_init, S_z x_N = z_final, E S x_N = 0
               U_abs >= +-(U - U_base)         (the 1-norm penalty through slacks)
               Phi >= 0, Phi_N = 0

Only A_lin, B_lin, bias, W, CJ, a and z_base change between SLP iterations; the
sparsity pattern, the bounds on columns and the cost never do.

Backends (one interface, `LPBackend`; the tests run the same cases on each):

* ``"highs"`` (default) - HiGHS through highspy: the sparse LP is assembled
  once with a fixed CSC pattern; each iteration writes the changed values into
  that array with one numpy assignment, passes the model again (`passModel`)
  and restores the previous optimal basis (`setBasis`), so the dual simplex
  warm-starts; presolve is off (it only costs time from a warm basis).
* ``"highs-coeff"`` - the same LP, but only the ~7 700 changed coefficients are
  written with `changeCoeff` (one Python call each) and the right-hand sides with
  `changeRowsBounds`; HiGHS keeps its basis itself.
* ``"cvxpy"`` - one cvxpy problem written with Parameters (DPP, asserted),
  solved with HiGHS (cvxpy gives HiGHS no starting basis).
* ``"cvxpy-rebuild"`` - a fresh cvxpy problem every iteration, as a user would
  first write it: the baseline of `bench/sea.py`.

Choice, by measurement (`python bench/sea.py`, 2 cores shared with other jobs,
load average about 4; compliant Draco, thesis-code; mean per iteration):

    backend         iter  total s  update ms  solve ms
    highs             19    1.33      0.42      62.8
    highs-coeff       19    1.69     24.8       58.2
    cvxpy (DPP)       15    9.13     36.4      545.7
    cvxpy-rebuild     19   43.0     187.3     2066.8

Passing the whole matrix costs 0.4 ms against 25 ms for 7 700 `changeCoeff`
calls; the warm start is what matters most (a cold HiGHS solve of this LP
takes 2 400-3 000 simplex iterations, 0.3-0.7 s; with the previous basis the
later iterations take 3-30 ms), and cvxpy cannot pass a basis to HiGHS, which
is why its DPP problem, though canonicalised once, stays 7x slower.  Without
presolve the warm-started solves are faster still (19 solves: 0.60 s against
0.75-0.86 s on a quieter machine).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np

from .errors import ModelError
from .linearize import DiscreteModel, Linearization
from .task import Task

__all__ = ["LP_BACKENDS", "LPSolution", "LPBackend", "HighsLP", "CvxpyLP", "make_lp"]

LP_BACKENDS = ("highs", "highs-coeff", "cvxpy", "cvxpy-rebuild")


@dataclass(frozen=True)
class LPSolution:
    """One LP solve: `ok` is True only for a proven optimum (an "inaccurate"
    optimum counts as failure, as CVX's 'Inaccurate/Solved' did, sea-slp.md 5.1.9)."""

    ok: bool
    status: str
    x: np.ndarray | None = None
    u: np.ndarray | None = None
    phi: np.ndarray | None = None
    objective: float = float("nan")

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, u, phi) of an optimum; a `ModelError` for a failed solve."""
        if not self.ok or self.x is None or self.u is None or self.phi is None:
            raise ModelError(f"the LP has no solution ({self.status})")
        return self.x, self.u, self.phi


class LPBackend(Protocol):
    """The LP of one (model, task), built once; `update` then `solve` per iteration."""

    def update(self, lin: Linearization, z_base: np.ndarray, trust_region: float) -> None: ...

    def solve(self) -> LPSolution: ...


def _z_bounds(task: Task, z_base: np.ndarray, trust_region: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-step actuator-length interval: the limits intersected with the trust region."""
    return (np.maximum(task.z_min, z_base - trust_region),
            np.minimum(task.z_max, z_base + trust_region))


def _wrench_rhs(lin: Linearization) -> np.ndarray:
    W, CJ, a_hat = lin.contact_terms()
    return W - np.einsum("nwi,ni->nw", CJ, a_hat)


class _Triplets:
    """Sparse-matrix entries collected block by block; blocks that change are remembered."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.count = 0

    def add(self, rows, cols, vals=None) -> slice:
        rows, cols = np.broadcast_arrays(np.asarray(rows), np.asarray(cols))
        vals = np.ones(rows.size) if vals is None else np.broadcast_to(vals, rows.shape).ravel()
        rows, cols = rows.ravel(), cols.ravel()
        self.rows.append(rows)
        self.cols.append(cols)
        self.vals.append(np.asarray(vals, dtype=float))
        sl = slice(self.count, self.count + rows.size)
        self.count += rows.size
        return sl

    def arrays(self):
        return np.concatenate(self.rows), np.concatenate(self.cols), np.concatenate(self.vals)


@lru_cache(maxsize=1)
def _quiet_highs_class(highspy):
    class QuietHighs(highspy.Highs):
        """`highspy.Highs` whose banner never reaches the terminal.  highspy's
        constructor enables its callbacks, and HiGHS writes its banner ("Running
        HiGHS ...") at that moment, before a caller could set an option; the
        constructor calls this method, so `log_to_console` is off just before.  The
        banner then goes to the log alone (there is none), and HiGHS, which writes
        it once per process, writes it to the terminal for no later solver either
        (cvxpy's)."""

        def enableCallbacks(self) -> None:
            self.setOptionValue("log_to_console", False)
            super().enableCallbacks()

    return QuietHighs


def _quiet_highs(highspy):
    """A HiGHS solver that prints nothing on standard output or error (no banner, no log)."""
    h = _quiet_highs_class(highspy)()
    h.setOptionValue("output_flag", False)
    return h


class HighsLP:
    """The LP assembled once as a sparse matrix and kept in one `highspy.Highs` object."""

    def __init__(self, model: DiscreteModel, task: Task, x_init: np.ndarray, u_base: np.ndarray,
                 *, mode: str = "pass") -> None:
        import highspy

        if mode not in ("coeff", "pass"):
            raise ModelError(f"unknown HiGHS update mode {mode!r}; known: coeff, pass")
        self.mode, self.model, self.task = mode, model, task
        act = model.actuator
        N, nx, p, dt = task.N, act.nx, act.p, model.dt
        contact = model.robot.contact
        nc = 0 if contact is None else contact.basis.shape[0]
        self.N, self.nx, self.p, self.nc = N, nx, p, nc
        n1 = np.arange(N - 1)
        n_: np.ndarray  # index grids of 2 or 3 axes, from np.meshgrid
        k_: np.ndarray
        e_: np.ndarray
        # column offsets
        oP = N * nx
        oU = oP + N * nc
        oA = oU + (N - 1) * p
        ncol = oA + (N - 1) * p
        self._oP, self._oU, self._oA = oP, oU, oA
        T = _Triplets()
        r = 0
        # dynamics: x_{n+1} - A_lin x_n - B_lin u_n = bias_n
        n_, k_ = np.meshgrid(n1, np.arange(nx), indexing="ij")
        T.add(n_ * nx + k_, (n_ + 1) * nx + k_)
        n_, k_, j_ = np.meshgrid(n1, np.arange(nx), np.arange(nx), indexing="ij")
        self._sA = T.add(n_ * nx + k_, n_ * nx + j_)
        n_, k_, i_ = np.meshgrid(n1, np.arange(nx), np.arange(p), indexing="ij")
        self._sB = T.add(n_ * nx + k_, oU + n_ * p + i_)
        self._rows_dyn = np.arange(r, r + (N - 1) * nx, dtype=np.int32)
        r += (N - 1) * nx
        # contact wrench: basis^T Phi_n - CJ_n S (x_{n+1} - x_n)/dT = W_n - CJ_n a_n
        self._rows_w = np.zeros(0, dtype=np.int32)
        if contact is not None and nc:
            n_, w_, c_ = np.meshgrid(n1, np.arange(3), np.arange(nc), indexing="ij")
            T.add(r + n_ * 3 + w_, oP + n_ * nc + c_, contact.basis[c_, w_])
            si, sk = np.nonzero(act.S)
            self._S_i, self._S_k, self._S_v = si, sk, act.S[si, sk]
            n_, w_, e_ = np.meshgrid(n1, np.arange(3), np.arange(si.size), indexing="ij")
            self._sWn1 = T.add(r + n_ * 3 + w_, (n_ + 1) * nx + sk[e_])
            self._sWn0 = T.add(r + n_ * 3 + w_, n_ * nx + sk[e_])
            self._rows_w = np.arange(r, r + (N - 1) * 3, dtype=np.int32)
            r += (N - 1) * 3
        # actuator lengths (limits and trust region) at every step, then z_N = z_final
        zi, zk = np.nonzero(act.Sz)
        n_, e_ = np.meshgrid(np.arange(N), np.arange(zi.size), indexing="ij")
        T.add(r + n_ * p + zi[e_], n_ * nx + zk[e_], act.Sz[zi, zk][e_])
        self._rows_z = np.arange(r, r + N * p, dtype=np.int32)
        r += N * p
        T.add(r + zi, (N - 1) * nx + zk, act.Sz[zi, zk])
        rows_final = np.arange(r, r + p)
        r += p
        # E S x_N = 0
        E = task.final_velocity_equalities
        ES = E @ act.S
        ne = E.shape[0]
        if ne:
            er, ek = np.nonzero(ES)
            T.add(r + er, (N - 1) * nx + ek, ES[er, ek])
        rows_vel = np.arange(r, r + ne)
        r += ne
        # epigraph of |U - U_base|: U_abs - U >= -U_base and U_abs + U >= U_base
        m = (N - 1) * p
        T.add(r + np.arange(m), oA + np.arange(m))
        T.add(r + np.arange(m), oU + np.arange(m), -1.0)
        T.add(r + m + np.arange(m), oA + np.arange(m))
        T.add(r + m + np.arange(m), oU + np.arange(m), 1.0)
        rows_epi = np.arange(r, r + 2 * m)
        r += 2 * m
        nrow = r
        ub = np.tile(np.asarray(u_base, dtype=float), N - 1)
        self.row_lo = np.full(nrow, -np.inf)
        self.row_hi = np.full(nrow, np.inf)
        self.row_lo[rows_final] = self.row_hi[rows_final] = task.z_final
        self.row_lo[rows_vel] = self.row_hi[rows_vel] = 0.0
        self.row_lo[rows_epi] = np.concatenate([-ub, ub])
        # column bounds and cost
        lo, hi = np.full(ncol, -np.inf), np.full(ncol, np.inf)
        xlo, xhi = np.full(nx, -np.inf), np.full(nx, np.inf)
        for sel, bound in ((act.S_delta, task.delta_max), (act.S_motor_velocity, task.motor_velocity_max)):
            k = np.nonzero(sel)[1]
            xlo[k], xhi[k] = -bound, bound
        lo[:oP], hi[:oP] = np.tile(xlo, N), np.tile(xhi, N)
        lo[:nx] = hi[:nx] = np.asarray(x_init, dtype=float)
        lo[oP:oU] = 0.0
        hi[oP + (N - 1) * nc:oU] = 0.0                        # Phi_N = 0
        lo[oU:oA], hi[oU:oA] = -task.current_max, task.current_max
        lo[oA:] = 0.0
        cost = np.zeros(ncol)
        cost[(N - 1) * nx:N * nx] = -(task.velocity_gain @ act.S)
        cost[oA:] = task.alpha
        cost[oP:oP + (N - 1) * nc] = task.gamma
        # CSC with a fixed pattern: `self._pos[t]` is where triplet t lives in `value`
        rows, cols, vals = T.arrays()
        order = np.lexsort((rows, cols))
        self._pos = np.empty_like(order)
        self._pos[order] = np.arange(order.size)
        self._rows, self._cols = rows.astype(np.int32), cols.astype(np.int32)
        self.value = vals[order].copy()
        self.index = rows[order].astype(np.int32)
        self.start = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=ncol))]).astype(np.int32)
        self.ncol, self.nrow = ncol, nrow
        self.cost, self.col_lo, self.col_hi = cost, lo, hi
        self._highspy = highspy
        self._integrality = np.zeros(ncol, dtype=np.int32)      # all continuous
        self.h: highspy.Highs = _quiet_highs(highspy)
        # measured: from the previous optimal basis, simplex without presolve is faster
        # (compliant Draco, 19 solves: 0.60-0.62 s against 0.75-0.86 s with presolve)
        self.h.setOptionValue("presolve", "off")
        self._pass()
        self._changed = np.concatenate([np.arange(s.start, s.stop) for s in
                                        ([self._sA, self._sB] + ([self._sWn1, self._sWn0] if nc else []))])
        self._basis: highspy.HighsBasis | None = None

    def _pass(self) -> None:
        self.h.passModel(self.ncol, self.nrow, self.value.size,
                         int(self._highspy.MatrixFormat.kColwise),
                         int(self._highspy.ObjSense.kMinimize), 0.0,
                         self.cost, self.col_lo, self.col_hi, self.row_lo, self.row_hi,
                         self.start[:-1], self.index, self.value, self._integrality)

    def _triplet_values(self, lin: Linearization) -> np.ndarray:
        N, dt = self.N, self.model.dt
        parts = [-lin.A_lin[:N - 1].ravel(), -lin.B_lin[:N - 1].ravel()]
        if self.nc:
            # CJ_n S / dT on x_{n+1}, its negative on x_n (entries along S's nonzeros)
            g = lin.contact_terms()[1][:, :, self._S_i] * self._S_v / dt
            parts += [-g.ravel(), g.ravel()]
        return np.concatenate(parts)

    def update(self, lin: Linearization, z_base: np.ndarray, trust_region: float) -> None:
        N = self.N
        vals = self._triplet_values(lin)
        self.value[self._pos[self._changed]] = vals
        self.row_lo[self._rows_dyn] = self.row_hi[self._rows_dyn] = lin.bias[:N - 1].ravel()
        if self.nc:
            self.row_lo[self._rows_w] = self.row_hi[self._rows_w] = _wrench_rhs(lin).ravel()
        zlo, zhi = _z_bounds(self.task, np.asarray(z_base), trust_region)
        self.row_lo[self._rows_z], self.row_hi[self._rows_z] = zlo.ravel(), zhi.ravel()
        if self.mode == "pass":
            self._pass()
            if self._basis is not None:
                self.h.setBasis(self._basis)
            return
        h = self.h
        for r, c, v in zip(self._rows[self._changed].tolist(), self._cols[self._changed].tolist(),
                           vals.tolist()):
            h.changeCoeff(r, c, v)
        rows = np.concatenate([self._rows_dyn, self._rows_w, self._rows_z])
        # highspy's stub (1.16) omits Highs.changeRowsBounds, which every version has
        h.changeRowsBounds(rows.size, rows, self.row_lo[rows],  # type: ignore[attr-defined]
                           self.row_hi[rows])

    def solve(self) -> LPSolution:
        h = self.h
        h.run()
        status = h.getModelStatus()
        name = h.modelStatusToString(status)
        if status != self._highspy.HighsModelStatus.kOptimal:
            return LPSolution(ok=False, status=name)
        if self.mode == "pass":
            self._basis = h.getBasis()
        col = np.asarray(h.getSolution().col_value)
        N, nx, p, nc = self.N, self.nx, self.p, self.nc
        return LPSolution(ok=True, status=name, x=col[:self._oP].reshape(N, nx),
                          u=col[self._oU:self._oA].reshape(N - 1, p),
                          phi=col[self._oP:self._oU].reshape(N, nc),
                          objective=float(h.getInfo().objective_function_value))


class CvxpyLP:
    """The same LP written in cvxpy.

    `parametric=True`: built once with Parameters for everything that changes,
    checked DPP (so cvxpy canonicalises once and only maps parameter values
    afterwards).  `parametric=False`: a fresh problem from the numbers at each
    `update`, the way one first writes it (the benchmark's baseline).
    """

    def __init__(self, model: DiscreteModel, task: Task, x_init: np.ndarray, u_base: np.ndarray,
                 *, parametric: bool = True) -> None:
        import cvxpy as cp
        try:
            import highspy
        except ImportError:  # pragma: no cover - cvxpy may solve with HiGHS through scipy
            pass
        else:
            _quiet_highs(highspy)  # HiGHS' banner, written once, goes nowhere (QuietHighs)

        self._cp, self.model, self.task = cp, model, task
        self.x_init, self.u_base = np.asarray(x_init, float), np.asarray(u_base, float)
        self.parametric = parametric
        act = model.actuator
        self.nc = 0 if model.robot.contact is None else model.robot.contact.basis.shape[0]
        N, nx, p = task.N, act.nx, act.p
        if parametric:
            self._par: dict[str, cp.Parameter | list[cp.Parameter]] = {
                "A": [cp.Parameter((nx, nx)) for _ in range(N - 1)],
                "B": [cp.Parameter((nx, p)) for _ in range(N - 1)],
                "bias": cp.Parameter((N - 1, nx)),
                "zlo": cp.Parameter((N, p)), "zhi": cp.Parameter((N, p)),
            }
            if self.nc:
                self._par["CJ"] = [cp.Parameter((3, p)) for _ in range(N - 1)]
                self._par["wrhs"] = cp.Parameter((N - 1, 3))
            self.problem = self._build(self._par)
            if not self.problem.is_dpp():
                raise ModelError("the parametric SEA LP is not DPP")
        self.problem = getattr(self, "problem", None)

    def _build(self, d):
        cp, act, task, model = self._cp, self.model.actuator, self.task, self.model
        N, nx, p, nc = task.N, act.nx, act.p, self.nc
        X = cp.Variable((N, nx))
        U = cp.Variable((N - 1, p))
        Ua = cp.Variable((N - 1, p))
        self._vars = (X, U, Ua)
        cons = [X[0] == self.x_init]
        for n in range(N - 1):
            cons.append(X[n + 1] == d["A"][n] @ X[n] + d["B"][n] @ U[n] + d["bias"][n])
        Z = X @ act.Sz.T
        cons += [Z >= d["zlo"], Z <= d["zhi"], Z[N - 1] == task.z_final]
        if act.S_delta.shape[0]:
            cons.append(cp.abs(X @ act.S_delta.T) <= task.delta_max)
        cons += [cp.abs(X @ act.S_motor_velocity.T) <= task.motor_velocity_max,
                 cp.abs(U) <= task.current_max,
                 Ua >= U - self.u_base, Ua >= -(U - self.u_base)]
        zdN = act.S @ X[N - 1]
        if task.final_velocity_equalities.shape[0]:
            cons.append(task.final_velocity_equalities @ zdN == 0)
        cost = -(task.velocity_gain @ zdN) + task.alpha * cp.sum(Ua)
        if nc:
            Phi = cp.Variable((N, nc))
            self._vars += (Phi,)
            basis = model.robot.contact.basis
            zd = X @ act.S.T
            for n in range(N - 1):
                cons.append(basis.T @ Phi[n] == d["CJ"][n] @ (zd[n + 1] - zd[n]) / model.dt
                            + d["wrhs"][n])
            cons += [Phi >= 0, Phi[N - 1] == 0]
            cost = cost + task.gamma * cp.sum(Phi[:N - 1])
        return cp.Problem(cp.Minimize(cost), cons)

    def _numbers(self, lin: Linearization, z_base: np.ndarray, trust_region: float) -> dict:
        N = self.task.N
        zlo, zhi = _z_bounds(self.task, np.asarray(z_base), trust_region)
        d = {"A": list(lin.A_lin[:N - 1]), "B": list(lin.B_lin[:N - 1]),
             "bias": lin.bias[:N - 1], "zlo": zlo, "zhi": zhi}
        if self.nc:
            d["CJ"] = list(lin.contact_terms()[1])
            d["wrhs"] = _wrench_rhs(lin)
        return d

    def update(self, lin: Linearization, z_base: np.ndarray, trust_region: float) -> None:
        d = self._numbers(lin, z_base, trust_region)
        if not self.parametric:
            self.problem = self._build(d)
            return
        for k, v in d.items():
            par = self._par[k]
            if isinstance(par, list):
                for one, val in zip(par, v):
                    one.value = val
            else:
                par.value = v

    def solve(self) -> LPSolution:
        cp = self._cp
        try:
            with warnings.catch_warnings():
                # cvxpy's bound propagation multiplies inf bounds by 0 (a NaN it
                # discards), and the rebuilt problem falls back to the SciPy
                # canonicaliser: neither changes the LP
                warnings.filterwarnings("ignore", "invalid value encountered", RuntimeWarning)
                warnings.filterwarnings("ignore", ".*CPP backend", UserWarning)
                self.problem.solve(solver=cp.HIGHS)
        except cp.SolverError as exc:
            return LPSolution(ok=False, status=f"solver error: {exc}")
        status = self.problem.status
        if status != cp.OPTIMAL:
            return LPSolution(ok=False, status=status)
        X, U, Ua = self._vars[:3]
        phi = self._vars[3].value if self.nc else np.zeros((self.task.N, 0))
        return LPSolution(ok=True, status=status, x=X.value, u=U.value, phi=phi,
                          objective=float(self.problem.value))


def make_lp(backend: str, model: DiscreteModel, task: Task, x_init: np.ndarray,
            u_base: np.ndarray) -> LPBackend:
    """The LP of (model, task) with the named backend (one of `LP_BACKENDS`)."""
    if backend == "highs":
        return HighsLP(model, task, x_init, u_base, mode="pass")
    if backend == "highs-coeff":
        return HighsLP(model, task, x_init, u_base, mode="coeff")
    if backend == "cvxpy":
        return CvxpyLP(model, task, x_init, u_base, parametric=True)
    if backend == "cvxpy-rebuild":
        return CvxpyLP(model, task, x_init, u_base, parametric=False)
    raise ModelError(f"unknown LP backend {backend!r}; known: {', '.join(LP_BACKENDS)}")
