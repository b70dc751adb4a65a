"""A sequential quadratic programming (SQP) solver for min f(x) subject to g(x) ≥ 0.

Made for the gait problem's shape: ~50–200 variables, ~50–6 000 dense
one-sided rows of which a few tens are active at the optimum, exact first
derivatives, no second derivatives, and a sequence of nearby problems (the
walker–bridge coupling re-optimises the gait for slightly different support
accelerations) that should start from where the previous one ended.

Algorithm
---------
At the iterate x_k with multipliers λ_k and a positive definite matrix B_k:

1. **Row screening.** The QP holds the rows with slack g_i(x_k) below
   ``screening_margin`` plus the previous active set. After it is solved,
   every row's linearisation g_i + ∇g_i d is checked (one matrix–vector
   product); rows it violates join and the QP is solved again from its
   active set. The step is therefore that of the QP on *all* rows (a convex
   QP's solution on a subset of rows that satisfies the rest is the
   solution on all rows), at the cost of the few tens of rows near activity.
2. **QP subproblem** min ½ dᵀB d + ∇fᵀd s.t. g + J d ≥ 0 on ``daqp``
   (:mod:`hsi_pin.gait.qp`), warm-started from the previous active set;
   inconsistent linearisations are solved in elastic form.
3. **Verdict** at x_k from the QP's multipliers (λ ≥ 0 by construction):
   stationarity ‖∇f − Jᵀλ‖∞ / max(1, ‖∇f‖∞), complementarity
   max_i λ_i |g_i| / max(1, ‖∇f‖∞) and the largest violation of *all* rows.
   The run stops converged when the violation is within
   ``feasibility_tolerance`` and stationarity and complementarity are within
   ``kkt_tolerance``, or when the violation is within tolerance and the QP
   predicts an objective decrease below ``tolerance`` (SLSQP's criterion),
   in which case the KKT residual is still reported and must be within
   ``kkt_tolerance`` for ``converged``. The first time the QP predicts no
   decrease at a point that is not stationary, the quasi-Newton matrix is
   restarted instead (an inherited matrix, e.g. a coarser grid's, can be too
   large along the directions still to go).
4. **Line search** on the ℓ1 exact penalty φ(x) = f(x) + ρ Σ max(0, −g_i(x))
   over all rows, with ρ ≥ ‖λ‖∞ (so that d is a descent direction of φ;
   Powell's rule lets ρ follow the multipliers down slowly). Trial points
   need values only (``values``). The test is non-monotone: a step must
   decrease the largest φ of the last ``nonmonotone_window`` accepted
   iterates (Grippo, Lampariello & Lucidi 1986), which lets full steps
   through the curved contact rows. Measured on two states of the default
   gait: windows 1 / 4 / 8 took 60 / 48 / 40 evaluations on one and
   88 / 90 / 92 on the other (E_m within 0.15 J); 4 is the default.
   A rejected full step may first try a second-order correction (one more
   QP with the constraint values at the trial point, against the Maratos
   effect; ``second_order_correction``), then backtracks by safeguarded
   quadratic interpolation of φ.
5. **Feasibility restoration**, once per run: at a point that is slightly
   infeasible (violation within 100× ``feasibility_tolerance``) but already
   stationary with the multipliers it starts with (a nearby problem's
   optimum: the coupling's next re-optimisation, an exchange re-solve), the
   first step is the least change min ‖d‖² s.t. g + J d ≥ 0. A full step
   there would also move x along the flat directions of the cost by about
   the optimiser's resolution, and the walker–bridge fixed point would
   stall at that size (2–5e-3 of a_g, measured) instead of converging.
6. **Damped BFGS** (Powell 1978) on the Lagrangian gradient difference,
   with the first matrix scaled by sᵀy / sᵀs (Oren–Luenberger). Why not the exact
   Hessian: second derivatives of the RNEA are not available from
   Pinocchio's Python interface, and the Lagrangian Hessian is indefinite
   while the QP solver needs a positive definite matrix; damped BFGS keeps
   B positive definite with the curvature it has seen, and on ~50 variables
   converges superlinearly in tens of iterations.

Determinism: no randomness and no dependence on timing. The small linear
algebra goes through NumPy's BLAS; pin it to one thread
(:func:`hsi_pin._threads.single_threaded`) around the solve to make the
result independent of the machine's core count.

Interface
---------
:func:`minimize_sqp` takes plain callables and returns an
:class:`SQPResult`; its ``warm_start`` (quasi-Newton matrix, active set,
multipliers, penalty) can be passed to the next solve of a nearby problem.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import nnls

from hsi_pin._checks import FloatArray, is_integer, is_real, require
from hsi_pin.gait.qp import QPResult, solve_qp

Objective = Callable[[FloatArray], float]
Gradient = Callable[[FloatArray], FloatArray]
Constraints = Callable[[FloatArray], FloatArray]
Jacobian = Callable[[FloatArray], FloatArray]
Values = Callable[[FloatArray], "tuple[float, FloatArray]"]

# Hard caps on what a run can be asked for: iterations cost at least one
# evaluation and one QP each; a cap beyond these is a typo, not a wish.
_MAX_ITERATIONS = 100_000
_MAX_LINE_SEARCH = 60
_ARMIJO = 1e-4  # sufficient-decrease fraction of the merit's directional derivative
_DAMPING = 0.2  # Powell: keep sᵀy ≥ 0.2 sᵀBs


@dataclass(frozen=True)
class SQPSettings:
    """Settings of :func:`minimize_sqp`.

    Attributes
    ----------
    max_iterations : int
        Cap on SQP iterations (QP solves plus line search), 1 … 100 000.
    tolerance : float
        Stop when the QP predicts an objective decrease |∇fᵀd| below this
        (units of f; SLSQP's ``ftol``) at a feasible point. In (0, 1).
    feasibility_tolerance : float
        Largest accepted violation max(0, −g_i) over all rows (units of g).
        In (0, 1).
    kkt_tolerance : float
        Largest accepted relative stationarity ‖∇f − Jᵀλ‖∞ / max(1, ‖∇f‖∞)
        and complementarity max λ_i |g_i| / max(1, ‖∇f‖∞). In (0, 1).
    screening_margin : float
        Rows with slack g_i below this go to the QP (units of g); rows the
        QP step would violate are re-admitted whatever the margin;
        ``math.inf`` sends all rows.
    max_line_search_steps : int
        Trial points per line search before the quasi-Newton matrix is reset
        (once) and then the run stops, 1 … 60.
    second_order_correction : bool
        Try a second-order correction when the full step is rejected. Off by
        default: on the default gait it rescued 4 of ~30 rejected steps and
        cost more evaluations (83 against 74) than it saved.
    nonmonotone_window : int
        The line search accepts a step that decreases the largest merit of
        the last ``nonmonotone_window`` accepted iterates (1: monotone), 1 … 50.
    elastic_weight : float
        Cost per unit relaxation of inconsistent linearised rows, relative
        to max(1, ‖∇f‖∞); must exceed the multipliers expected.
    """

    max_iterations: int = 300
    tolerance: float = 1e-6
    feasibility_tolerance: float = 1e-6
    kkt_tolerance: float = 1e-3
    screening_margin: float = 0.02
    max_line_search_steps: int = 20
    second_order_correction: bool = False
    nonmonotone_window: int = 4
    elastic_weight: float = 100.0

    def __post_init__(self) -> None:
        owner = "SQPSettings"
        require(is_integer(self.max_iterations)
                and 1 <= self.max_iterations <= _MAX_ITERATIONS, owner, "max_iterations",
                self.max_iterations, f"an integer in 1..{_MAX_ITERATIONS}")
        require(is_integer(self.max_line_search_steps)
                and 1 <= self.max_line_search_steps <= _MAX_LINE_SEARCH, owner,
                "max_line_search_steps", self.max_line_search_steps,
                f"an integer in 1..{_MAX_LINE_SEARCH}")
        for key in ("tolerance", "feasibility_tolerance", "kkt_tolerance"):
            value = getattr(self, key)
            require(is_real(value) and 0.0 < value < 1.0, owner, key, value,
                    "a number in (0, 1) (a relative or small absolute tolerance)")
        margin = self.screening_margin
        require(isinstance(margin, (int, float)) and not isinstance(margin, bool)
                and not math.isnan(margin) and margin > 0.0, owner, "screening_margin",
                margin, "a positive number (math.inf for all rows)")
        require(is_integer(self.nonmonotone_window) and 1 <= self.nonmonotone_window <= 50,
                owner, "nonmonotone_window", self.nonmonotone_window, "an integer in 1..50")
        require(isinstance(self.second_order_correction, bool), owner,
                "second_order_correction", self.second_order_correction, "True or False")
        require(is_real(self.elastic_weight) and self.elastic_weight >= 1.0, owner,
                "elastic_weight", self.elastic_weight, "a number >= 1")


@dataclass(frozen=True)
class SQPWarmStart:
    """What a later solve of a nearby problem can start from.

    Attributes
    ----------
    hessian : ndarray, shape (n, n)
        The damped BFGS matrix at the end of the run (positive definite).
    active : ndarray of bool, shape (rows,)
        Rows active at the end of the run.
    multipliers : ndarray, shape (rows,)
        Their multipliers (zero off the active set).
    penalty : float
        The merit function's penalty ρ.
    """

    hessian: FloatArray
    active: np.ndarray
    multipliers: FloatArray
    penalty: float


@dataclass
class SQPResult:
    """Outcome of :func:`minimize_sqp` (returned whether or not it converged).

    Attributes
    ----------
    x : ndarray, shape (n,)
        The last accepted iterate (the one the verdict is about).
    f : float
        f(x).
    multipliers : ndarray, shape (rows,)
        λ ≥ 0 with ∇f(x) ≈ J(x)ᵀλ (zero on inactive rows).
    iterations : int
        QP subproblems solved at accepted iterates.
    evaluations : int
        Points at which values were computed (start and trial points).
    derivative_evaluations : int
        Points at which ∇f and J were computed (accepted points).
    status : str
        ``"converged"``, ``"converged (small predicted decrease)"``,
        ``"iteration limit"``, ``"line search failed"``, ``"QP failed"`` or
        ``"not converged (small predicted decrease)"``.
    converged : bool
        Feasible within ``feasibility_tolerance`` and KKT within
        ``kkt_tolerance``.
    message : str
        One line: the status with the numbers it was judged on.
    kkt_residual : float
        Relative stationarity ‖∇f − Jᵀλ‖∞ / max(1, ‖∇f‖∞) at x.
    complementarity : float
        max λ_i |g_i(x)| / max(1, ‖∇f‖∞).
    max_violation : float
        max(0, −min g(x)) over all rows.
    history : list of dict
        Per iteration: ``iteration``, ``f``, ``max_violation``,
        ``kkt_residual``, ``step_norm``, ``alpha``, ``qp_rows``,
        ``qp_iterations``, ``active``, ``penalty``, ``evaluations`` (so far),
        ``trials`` (points the line search tried), ``soc`` (1 when a
        second-order correction was accepted), ``predicted_decrease`` (|∇fᵀd|,
        the QP model's decrease of f along the step).
    warm_start : SQPWarmStart
    """

    x: FloatArray
    f: float
    multipliers: FloatArray
    iterations: int
    evaluations: int
    derivative_evaluations: int
    status: str
    converged: bool
    message: str
    kkt_residual: float
    complementarity: float
    max_violation: float
    history: list[dict[str, float]] = field(default_factory=list)
    warm_start: SQPWarmStart | None = None


def _violation(g: FloatArray) -> float:
    return float(max(0.0, -float(g.min()))) if g.size else 0.0


def _l1(g: FloatArray) -> float:
    return float(np.sum(np.maximum(-g, 0.0)))


def minimize_sqp(
    fun: Objective,
    grad: Gradient,
    constraints: Constraints,
    jacobian: Jacobian,
    x0: FloatArray,
    settings: SQPSettings | None = None,
    values: Values | None = None,
    warm_start: SQPWarmStart | None = None,
    callback: Callable[[FloatArray, dict[str, float]], None] | None = None,
) -> SQPResult:
    """Minimise f(x) subject to g(x) ≥ 0 by SQP with damped BFGS and an ℓ1 merit.

    Parameters
    ----------
    fun : callable
        x → f(x), float.
    grad : callable
        x → ∇f(x), shape (n,).
    constraints : callable
        x → g(x), shape (rows,); satisfied when ≥ 0.
    jacobian : callable
        x → ∂g/∂x, shape (rows, n).
    x0 : ndarray, shape (n,)
    settings : SQPSettings, optional
    values : callable, optional
        x → (f(x), g(x)) without derivatives, for line-search trial points;
        default ``(fun(x), constraints(x))``.
    warm_start : SQPWarmStart, optional
        From a previous :class:`SQPResult` of a nearby problem: its matrix is
        used if it is n × n, its active set and multipliers if the row count
        matches.
    callback : callable, optional
        ``callback(x, entry)`` after each accepted step: the new iterate and
        the iteration's history entry (a dict).

    Returns
    -------
    SQPResult
    """
    s = settings or SQPSettings()
    x = np.array(x0, dtype=float).ravel()
    n = x.size
    require(n >= 1 and bool(np.all(np.isfinite(x))), "minimize_sqp", "x0", "…",
            "a non-empty finite vector")
    if values is None:
        def values(z: FloatArray) -> tuple[float, FloatArray]:
            return float(fun(z)), np.asarray(constraints(z), dtype=float)

    n_val = n_der = 0

    def value_at(z: FloatArray) -> tuple[float, FloatArray]:
        nonlocal n_val
        n_val += 1
        fz, gz = values(z)
        return float(fz), np.asarray(gz, dtype=float).ravel()

    def derivatives_at(z: FloatArray) -> tuple[FloatArray, FloatArray]:
        nonlocal n_der
        n_der += 1
        return (np.asarray(grad(z), dtype=float).ravel(),
                np.asarray(jacobian(z), dtype=float).reshape(-1, n))

    fx, gx = value_at(x)
    gradf, jac = derivatives_at(x)
    m = gx.size
    if jac.shape[0] != m:
        raise ValueError(f"jacobian has {jac.shape[0]} rows but constraints {m}")

    fresh = True
    b_mat = np.eye(n)
    active = np.zeros(m, dtype=bool)
    lam = np.zeros(m)
    rho = 0.0
    if warm_start is not None:
        if warm_start.hessian.shape == (n, n):
            b_mat = np.array(warm_start.hessian, dtype=float)
            fresh = False
        if warm_start.active.shape == (m,):
            active = np.array(warm_start.active, dtype=bool)
            lam = np.array(warm_start.multipliers, dtype=float)
        rho = float(warm_start.penalty)

    history: list[dict[str, float]] = []
    status = "iteration limit"
    kkt = compl = math.inf
    lam_verdict = lam
    recent = [(fx, _l1(gx))]  # (f, ℓ1 violation) of the accepted iterates
    reset_done = False
    iterations = 0

    def qp_step(g_rows: FloatArray, start_active: np.ndarray,
                rows: np.ndarray) -> tuple[QPResult, np.ndarray]:
        """The QP on the screened rows, re-admitting rows its step would violate."""
        weight = s.elastic_weight * max(1.0, float(np.max(np.abs(gradf))))
        while True:
            idx = np.flatnonzero(rows)
            res = solve_qp(b_mat, gradf, jac[idx], -g_rows[idx], start_active[idx],
                           elastic_weight=weight)
            if not res.ok:
                return res, rows
            lin = g_rows + jac @ res.step
            # a tiny tolerance: rows the QP holds at zero show rounding-level negatives
            tol = 1e-10 * max(1.0, float(np.max(np.abs(g_rows))))
            late = ~rows & (lin < -(tol + (res.relaxation if res.elastic else 0.0)))
            if not np.any(late):
                return res, rows
            rows = rows | late
            start_active = start_active.copy()
            start_active[idx] = res.active

    restored = False

    def restore_first(g: FloatArray, gradient: FloatArray, jacobian: FloatArray, lam: FloatArray,
                 active: np.ndarray) -> bool:
        """Whether to restore feasibility first: once per run, at a point within 100× the
        feasibility tolerance that its multipliers already make stationary."""
        nonlocal restored
        viol = _violation(g)
        if restored or not s.feasibility_tolerance < viol <= 100.0 * s.feasibility_tolerance:
            return False
        scale = max(1.0, float(np.max(np.abs(gradient))))
        _, kkt, compl = _best_multipliers(gradient, jacobian, g, lam, active, scale)
        restored = kkt <= s.kkt_tolerance and compl <= s.kkt_tolerance
        return restored

    while True:
        if iterations < s.max_iterations and restore_first(gx, gradf, jac, lam, active):
            # stationary, slightly infeasible (a nearby problem's optimum): the least change
            # min ‖d‖² s.t. g + J d ≥ 0 instead of a full step, which would also move the
            # point along the flat directions of the cost by the optimiser's resolution
            rows = (gx < s.screening_margin) | active
            idx = np.flatnonzero(rows)
            fix = solve_qp(np.eye(n), np.zeros(n), jac[idx], -gx[idx], active[idx])
            if fix.ok and not fix.elastic:
                z = x + fix.step
                fz, gz = value_at(z)
                if _violation(gz) <= s.feasibility_tolerance and math.isfinite(fz):
                    iterations += 1
                    history.append({
                        "iteration": iterations - 1, "f": fx, "max_violation": _violation(gx),
                        "kkt_residual": math.nan, "complementarity": math.nan,
                        "step_norm": float(np.max(np.abs(fix.step))), "alpha": 1.0,
                        "qp_rows": int(idx.size), "qp_iterations": fix.iterations,
                        "active": int(np.sum(fix.active)), "penalty": rho,
                        "evaluations": n_val - 1, "soc": 0, "trials": 1, "restoration": 1})
                    x, fx, gx = z, fz, gz
                    gradf, jac = derivatives_at(x)
                    recent.append((fx, _l1(gx)))
                    if callback is not None:
                        callback(x, history[-1])
        rows = (gx < s.screening_margin) | active
        res, rows = qp_step(gx, active, rows)
        if not res.ok:
            status = "QP failed"
            break
        idx = np.flatnonzero(rows)
        d = res.step
        lam = np.zeros(m)
        lam[idx] = res.multipliers
        active = np.zeros(m, dtype=bool)
        active[idx] = res.active

        # verdict at x from the QP's multipliers, or from the least-squares
        # multipliers of the same active set if those fit ∇f better
        scale = max(1.0, float(np.max(np.abs(gradf))))
        lam_verdict, kkt, compl = _best_multipliers(gradf, jac, gx, lam, active, scale)
        viol = _violation(gx)
        predicted = abs(float(gradf @ d))
        entry = {"iteration": iterations, "f": fx, "max_violation": viol,
                 "kkt_residual": kkt, "complementarity": compl,
                 "step_norm": float(np.max(np.abs(d))), "alpha": math.nan,
                 "qp_rows": int(rows.sum()), "qp_iterations": res.iterations,
                 "active": int(active.sum()), "penalty": rho, "evaluations": n_val,
                 "soc": 0, "trials": 0, "restoration": 0, "predicted_decrease": predicted}
        feasible = viol <= s.feasibility_tolerance
        if feasible and kkt <= s.kkt_tolerance and compl <= s.kkt_tolerance:
            status = "converged"
            history.append(entry)
            break
        if feasible and predicted <= s.tolerance and not res.elastic:
            if (kkt > s.kkt_tolerance or compl > s.kkt_tolerance) and not reset_done:
                # not stationary, yet the QP predicts no decrease: a matrix inherited from
                # another problem (a coarser grid's) can be too large along the directions
                # still to go; restart it once instead of stopping short
                reset_done = True
                b_mat = np.eye(n)
                fresh = True
                continue
            status = "small predicted decrease"
            history.append(entry)
            break
        if iterations >= s.max_iterations:
            history.append(entry)
            break
        iterations += 1

        # ℓ1 penalty: ρ ≥ ‖λ‖∞ makes d a descent direction; Powell's rule
        # lets it come down halfway towards ‖λ‖∞ when the multipliers shrink.
        lam_max = float(np.max(lam)) if m else 0.0
        rho = max(lam_max, 0.5 * (rho + lam_max)) + 1e-8 * scale
        phi0 = fx + rho * _l1(gx)
        # non-monotone reference (Grippo–Lampariello–Lucidi): the largest merit
        # of the last few accepted iterates, at today's penalty
        phi_ref = max(fr + rho * vr for fr, vr in recent[-s.nonmonotone_window:])
        slope = float(gradf @ d) - rho * _l1(gx)
        if res.elastic:
            # only part of the infeasibility is removed by the linearised step
            slope = float(gradf @ d) - rho * max(0.0, _l1(gx) - m * res.relaxation)
        slope = min(slope, -float(d @ b_mat @ d))  # strictly negative for d ≠ 0

        alpha = 1.0
        accepted = None
        for trial in range(s.max_line_search_steps):
            z = x + alpha * d
            fz, gz = value_at(z)
            phi = fz + rho * _l1(gz)
            if math.isfinite(phi) and phi <= phi_ref + _ARMIJO * alpha * slope:
                accepted = (z, fz, gz)
                break
            if trial == 0 and s.second_order_correction:
                # QP again with the constraint values at the trial point
                # (g(x+d) − J d instead of g): bends the step onto the curved rows
                g_soc = gz - jac @ d
                soc, _ = qp_step(g_soc, active, rows | (gz < s.screening_margin))
                if soc.ok and not soc.elastic:
                    zc = x + soc.step
                    fc, gc = value_at(zc)
                    phic = fc + rho * _l1(gc)
                    if math.isfinite(phic) and phic <= phi_ref + _ARMIJO * slope:
                        accepted = (zc, fc, gc)
                        entry["soc"] = 1
                        break
            denom = phi - phi0 - alpha * slope
            if math.isfinite(phi) and denom > 0.0:
                new = -slope * alpha * alpha / (2.0 * denom)
                alpha = min(max(new, 0.1 * alpha), 0.5 * alpha)
            else:
                alpha *= 0.1
        entry["alpha"] = alpha if accepted is not None else 0.0
        entry["trials"] = n_val - entry["evaluations"]
        history.append(entry)
        if accepted is None:
            if not reset_done:
                # a stale quasi-Newton matrix is the usual culprit: restart it once
                reset_done = True
                b_mat = np.eye(n)
                fresh = True
                continue
            status = "line search failed"
            break
        z, fz, gz = accepted
        gradz, jacz = derivatives_at(z)
        step = z - x
        y = (gradz - jacz.T @ lam) - (gradf - jac.T @ lam)
        b_mat, fresh = _damped_bfgs(b_mat, step, y, fresh)
        x, fx, gx, gradf, jac = z, fz, gz, gradz, jacz
        recent.append((fx, _l1(gx)))
        if callback is not None:
            callback(x, entry)

    viol = _violation(gx)
    converged = (viol <= s.feasibility_tolerance and kkt <= s.kkt_tolerance
                 and compl <= s.kkt_tolerance)
    if status == "small predicted decrease":
        status = ("converged (small predicted decrease)" if converged
                  else "not converged (small predicted decrease)")
    message = (f"SQP: {status} after {iterations} iterations; max violation {viol:.2e} "
               f"(tolerance {s.feasibility_tolerance:.0e}); KKT residual {kkt:.2e}, "
               f"complementarity {compl:.2e} (tolerance {s.kkt_tolerance:.0e})")
    warm = SQPWarmStart(hessian=b_mat.copy(), active=active.copy(), multipliers=lam.copy(),
                        penalty=rho)
    return SQPResult(x=x, f=fx, multipliers=lam_verdict, iterations=iterations, evaluations=n_val,
                     derivative_evaluations=n_der, status=status, converged=bool(converged),
                     message=message, kkt_residual=kkt, complementarity=compl,
                     max_violation=viol, history=history, warm_start=warm)


def minimize_problem(
    problem: object,
    x0: FloatArray,
    settings: SQPSettings | None = None,
    warm_start: SQPWarmStart | None = None,
    callback: Callable[[FloatArray, dict[str, float]], None] | None = None,
) -> SQPResult:
    """:func:`minimize_sqp` on an object with the gait problem's public methods.

    ``problem`` has ``objective``, ``objective_gradient``,
    ``constraint_values`` and ``constraint_jacobian`` (a
    :class:`~hsi_pin.gait.problem.GaitProblem`); if it also has
    ``values(x) -> (f, g)`` (a value-only evaluation), the line search uses it.
    """
    values = getattr(problem, "values", None)
    return minimize_sqp(problem.objective, problem.objective_gradient,  # type: ignore[attr-defined]
                        problem.constraint_values, problem.constraint_jacobian,  # type: ignore[attr-defined]
                        x0, settings, values=values if callable(values) else None,
                        warm_start=warm_start, callback=callback)


def _best_multipliers(gradf: FloatArray, jac: FloatArray, g: FloatArray, lam_qp: FloatArray,
                      active: np.ndarray, scale: float) -> tuple[FloatArray, float, float]:
    """Multipliers λ ≥ 0 for the verdict, with their stationarity and complementarity.

    The QP's λ satisfy ∇f + B d = Jᵀλ, so their residual is ‖B d‖, which a
    large quasi-Newton matrix keeps above the residual of the point itself.
    Non-negative least squares on the QP's active rows, min ‖J_Aᵀλ − ∇f‖
    with λ ≥ 0, is the first-order estimate at x (any λ ≥ 0 bounds the KKT
    residual from above); the smaller residual of the two is reported.
    """
    def measures(lam: FloatArray) -> tuple[float, float]:
        kkt = float(np.max(np.abs(gradf - jac.T @ lam))) / scale
        compl = float(np.max(lam * np.abs(g))) / scale if g.size else 0.0
        return kkt, compl

    kkt, compl = measures(lam_qp)
    idx = np.flatnonzero(active)
    if idx.size == 0:
        return lam_qp, kkt, compl
    sol, _ = nnls(jac[idx].T, gradf)
    lam_ls = np.zeros_like(lam_qp)
    lam_ls[idx] = sol
    kkt_ls, compl_ls = measures(lam_ls)
    if max(kkt_ls, compl_ls) < max(kkt, compl):
        return lam_ls, kkt_ls, compl_ls
    return lam_qp, kkt, compl


def _damped_bfgs(b_mat: FloatArray, s: FloatArray, y: FloatArray,
                 fresh: bool) -> tuple[FloatArray, bool]:
    """Powell's damped BFGS update of B (stays symmetric positive definite).

    y is replaced by θy + (1 − θ)Bs with θ chosen so that sᵀy ≥ 0.2 sᵀBs;
    on a fresh (identity) matrix with positive curvature, B is first scaled
    by sᵀy / sᵀs (Oren–Luenberger: the mean curvature along the first step).
    On the default gait that takes 46 iterations where no scaling takes 60
    and the inverse-BFGS choice yᵀy / sᵀy 166 (its large B makes the early
    steps short).
    """
    ss = float(s @ s)
    if ss == 0.0 or not np.all(np.isfinite(y)):
        return b_mat, fresh
    sy = float(s @ y)
    if fresh and sy > 0.0:
        b_mat = (sy / ss) * np.eye(s.size)
        fresh = False
    bs = b_mat @ s
    sbs = float(s @ bs)
    if sbs <= 0.0:
        return b_mat, fresh
    if sy < _DAMPING * sbs:
        theta = (1.0 - _DAMPING) * sbs / (sbs - sy)
        y = theta * y + (1.0 - theta) * bs
        sy = float(s @ y)
    b_mat = b_mat + np.outer(y, y) / sy - np.outer(bs, bs) / sbs
    return 0.5 * (b_mat + b_mat.T), fresh


__all__ = ["SQPResult", "SQPSettings", "SQPWarmStart", "minimize_problem", "minimize_sqp"]
