"""The SQP driver (:mod:`hsi_pin.gait.sqp`) against known optima, SLSQP and the KKT conditions.

Tolerances, and why
-------------------
* Known optima (a projection with a closed form; Hock–Schittkowski 21, 35,
  71 with their published optima): the solver stops on a relative KKT
  residual of 1e-8 here (tighter than the gait default), so x is within
  ~1e-6 and f within ~1e-8 relative of the optimum (the error in x is of the
  order of the residual over the smallest curvature, O(1) here).
* KKT at the returned point, checked independently of the solver's own
  numbers with the problem's exact derivatives: multipliers ≥ 0 exactly
  (the QP returns them so), complementarity λ_i g_i and stationarity
  ‖∇f − Jᵀλ‖∞ within the solver's tolerance, feasibility within its
  feasibility tolerance.
* SLSQP on the same functions (SciPy, ftol 1e-12) reaches the same optimum
  to 1e-6 in x on these strictly convex or isolated-minimum problems.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import minimize

from hsi_pin.errors import ParameterError
from hsi_pin.gait.optimise import initial_guess
from hsi_pin.gait.parameters import GaitParameters
from hsi_pin.gait.problem import GaitProblem, ProblemSettings
from hsi_pin.gait.qp import solve_qp
from hsi_pin.gait.sqp import SQPSettings, SQPWarmStart, minimize_sqp

TIGHT = SQPSettings(kkt_tolerance=1e-8, tolerance=1e-14, feasibility_tolerance=1e-10)


# --------------------------------------------------------------------------
# test problems: (f, ∇f, g, J, x0, x*, f*)


def projection():
    """min ½‖x − a‖² s.t. wᵀx ≤ β and x ≥ 0: a closed form when only the half-space binds."""
    a = np.array([2.0, 1.5, 1.0, 1.5, 3.0])
    w = np.array([1.0, 0.5, 0.25, 0.5, 1.0])
    beta = 5.0
    # a is interior to x ≥ 0 and the projection onto wᵀx = β stays ≥ 0
    x_star = a - (w @ a - beta) / (w @ w) * w
    assert np.all(x_star > 0)
    return (lambda x: 0.5 * float((x - a) @ (x - a)), lambda x: x - a,
            lambda x: np.concatenate([[beta - w @ x], x]),
            lambda x: np.vstack([-w, np.eye(5)]),
            np.zeros(5), x_star, 0.5 * float((x_star - a) @ (x_star - a)))


def hs21():
    """HS21: min 0.01 x1² + x2² − 100, 10 x1 − x2 ≥ 10, 2 ≤ x1 ≤ 50, |x2| ≤ 50; f* = −99.96."""
    return (lambda x: 0.01 * x[0] ** 2 + x[1] ** 2 - 100.0,
            lambda x: np.array([0.02 * x[0], 2.0 * x[1]]),
            lambda x: np.array([10 * x[0] - x[1] - 10, x[0] - 2, 50 - x[0], x[1] + 50,
                                50 - x[1]]),
            lambda x: np.array([[10.0, -1.0], [1, 0], [-1, 0], [0, 1], [0, -1]]),
            np.array([-1.0, -1.0]), np.array([2.0, 0.0]), -99.96)


def hs35():
    """HS35 (Beale): convex quadratic, x ≥ 0, x1 + x2 + 2 x3 ≤ 3; x* = (4/3, 7/9, 4/9), f* = 1/9."""
    def f(x):
        return (9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * x[0] ** 2 + 2 * x[1] ** 2 + x[2] ** 2
                + 2 * x[0] * x[1] + 2 * x[0] * x[2])

    def grad(x):
        return np.array([-8 + 4 * x[0] + 2 * x[1] + 2 * x[2], -6 + 4 * x[1] + 2 * x[0],
                         -4 + 2 * x[2] + 2 * x[0]])

    return (f, grad, lambda x: np.array([3 - x[0] - x[1] - 2 * x[2], *x]),
            lambda x: np.vstack([[-1.0, -1.0, -2.0], np.eye(3)]),
            np.array([0.5, 0.5, 0.5]), np.array([4 / 3, 7 / 9, 4 / 9]), 1 / 9)


def hs71(product: float = 25.0):
    """HS71 with its equality x·x = 40 as x·x ≤ 40 (it binds at the optimum, so the
    optimum is HS71's: f* = 17.0140173, x* = (1, 4.7429994, 3.8211503, 1.3794082))."""
    def g(x):
        return np.concatenate([[np.prod(x) - product, 40.0 - x @ x], x - 1.0, 5.0 - x])

    def jac(x):
        p = np.prod(x)
        return np.vstack([p / x, -2.0 * x, np.eye(4), -np.eye(4)])

    return (lambda x: x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
            lambda x: np.array([x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3],
                                x[0] * x[3] + 1, x[0] * (x[0] + x[1] + x[2])]),
            g, jac, np.array([1.0, 5.0, 5.0, 1.0]),
            np.array([1.0, 4.7429994, 3.8211503, 1.3794082]), 17.0140173)


PROBLEMS = {"projection": projection, "hs21": hs21, "hs35": hs35, "hs71": hs71}


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_known_optimum(name):
    f, grad, g, jac, x0, x_star, f_star = PROBLEMS[name]()
    res = minimize_sqp(f, grad, g, jac, x0, TIGHT)
    assert res.converged, res.message
    # HS71's published x* and f* have 8 significant digits
    atol = 2e-7 if name == "hs71" else 1e-6
    np.testing.assert_allclose(res.x, x_star, atol=atol)
    assert res.f == pytest.approx(f_star, rel=1e-8, abs=1e-8)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_same_optimum_as_slsqp(name):
    f, grad, g, jac, x0, _, _ = PROBLEMS[name]()
    res = minimize_sqp(f, grad, g, jac, x0, TIGHT)
    ref = minimize(f, x0, jac=grad, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": g, "jac": jac}],
                   options={"ftol": 1e-10, "maxiter": 500})
    # SLSQP's flag is not a verdict (it can stop with status 8 at the optimum): judge x
    assert -g(ref.x).min() <= 1e-8
    np.testing.assert_allclose(res.x, ref.x, atol=1e-6)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_kkt_conditions_hold_at_the_solution(name):
    f, grad, g, jac, x0, _, _ = PROBLEMS[name]()
    res = minimize_sqp(f, grad, g, jac, x0, TIGHT)
    lam, gx, gradf, jx = res.multipliers, g(res.x), grad(res.x), jac(res.x)
    scale = max(1.0, np.max(np.abs(gradf)))
    assert lam.shape == gx.shape
    assert np.all(lam >= 0.0)
    assert np.max(np.abs(gradf - jx.T @ lam)) / scale <= TIGHT.kkt_tolerance
    assert np.max(lam * np.abs(gx)) / scale <= TIGHT.kkt_tolerance
    assert -gx.min() <= TIGHT.feasibility_tolerance
    assert res.kkt_residual <= TIGHT.kkt_tolerance
    # some row binds at each of these optima, and its multiplier is positive
    assert np.any(lam > 1e-6)


def test_screening_gives_the_same_answer_as_all_rows():
    """Rows screened out and re-admitted: the same iterates as sending every row to the QP."""
    f, grad, g, jac, x0, _, _ = hs71()
    few = minimize_sqp(f, grad, g, jac, x0, SQPSettings(screening_margin=1e-3))
    every = minimize_sqp(f, grad, g, jac, x0, SQPSettings(screening_margin=math.inf))
    assert few.iterations == every.iterations
    np.testing.assert_allclose(few.x, every.x, rtol=0, atol=1e-12)
    assert min(h["qp_rows"] for h in few.history) < g(x0).size


def test_values_callable_is_used_for_trial_points():
    f, grad, g, jac, x0, x_star, _ = hs71()
    calls = []

    def values(x):
        calls.append(x.copy())
        return f(x), g(x)

    res = minimize_sqp(f, grad, g, jac, x0, TIGHT, values=values)
    assert len(calls) == res.evaluations >= res.iterations
    np.testing.assert_allclose(res.x, x_star, atol=2e-7)


def test_tiny_gait_same_optimum_as_slsqp(walker):
    """40 grid points, Fourier order 3, 3 cm contact band, 10 % double support (a
    small problem both solvers solve): the same E_m within 0.5 J (the issue's
    criterion; SLSQP to ftol 1e-8) and both feasible within 1e-6."""
    gait = replace(GaitParameters(), fourier_order=3, double_support_fraction=0.10)
    p = GaitProblem(walker, gait, ProblemSettings(grid_points=40, contact_band_m=0.03,
                                                  cop_margin_m=0.05))
    x0 = initial_guess(p.basis, walker)
    res = minimize_sqp(p.objective, p.objective_gradient, p.constraint_values,
                       p.constraint_jacobian, x0)
    ref = minimize(p.objective, x0, jac=p.objective_gradient, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": p.constraint_values,
                                 "jac": p.constraint_jacobian}],
                   options={"ftol": 1e-8, "maxiter": 300})
    assert res.converged, res.message
    assert p.max_violation(res.x) <= 1e-6 and p.max_violation(ref.x) <= 1e-6
    assert abs(p.energy_per_cycle_j(res.x) - p.energy_per_cycle_j(ref.x)) < 0.5


@pytest.fixture(scope="module")
def gait_problem(walker):
    return GaitProblem(walker, GaitParameters())


@pytest.fixture(scope="module")
def gait_optimum(gait_problem, walker):
    p = gait_problem
    x0 = initial_guess(p.basis, walker)
    return minimize_sqp(p.objective, p.objective_gradient, p.constraint_values,
                        p.constraint_jacobian, x0)


@pytest.mark.slow
def test_gait_optimum_is_a_kkt_point(gait_problem, gait_optimum):
    """The default rigid-ground gait: feasible, and KKT from exact derivatives at x."""
    p, res = gait_problem, gait_optimum
    assert res.converged, res.message
    s = SQPSettings()
    assert p.max_violation(res.x) <= s.feasibility_tolerance
    grad, jac, g = p.objective_gradient(res.x), p.constraint_jacobian(res.x), p.constraint_values(
        res.x)
    scale = max(1.0, np.max(np.abs(grad)))
    assert np.all(res.multipliers >= 0.0)
    assert np.max(np.abs(grad - jac.T @ res.multipliers)) / scale <= s.kkt_tolerance
    assert np.max(res.multipliers * np.abs(g)) / scale <= s.kkt_tolerance


@pytest.mark.slow
def test_warm_start_cuts_iterations_on_a_perturbed_gait(walker, gait_problem, gait_optimum):
    """The coupling's use: the same gait re-optimised on a support accelerating at
    a_g = 0.5 sin(2π f_p t) m/s², from the rigid optimum. Its quasi-Newton matrix and
    active set take fewer iterations than the optimum alone, to the same E_m."""
    p0 = gait_problem
    a_g = 0.5 * np.sin(2.0 * np.pi * p0.gait.pacing_hz * p0.t_s)
    p = GaitProblem(walker, p0.gait, p0.settings, support_acceleration_m_s2=a_g)
    args = (p.objective, p.objective_gradient, p.constraint_values, p.constraint_jacobian,
            gait_optimum.x)
    cold = minimize_sqp(*args)
    warm = minimize_sqp(*args, warm_start=gait_optimum.warm_start)
    assert cold.converged and warm.converged, (cold.message, warm.message)
    assert warm.iterations < cold.iterations
    # both stop at KKT 1e-3: E_m agrees far inside the 0.5 J the issue asks of two solvers
    assert abs(p.energy_per_cycle_j(warm.x) - p.energy_per_cycle_j(cold.x)) < 0.5


def test_deterministic():
    f, grad, g, jac, x0, _, _ = hs71()
    a = minimize_sqp(f, grad, g, jac, x0)
    b = minimize_sqp(f, grad, g, jac, x0)
    assert a.x.tobytes() == b.x.tobytes() and a.history == b.history


def test_stationary_slightly_infeasible_start_is_restored_by_the_least_change():
    """min x0 s.t. x0 ≥ 1, flat in x1: from x0 = 1 − 1e-5 with the multiplier of its active
    row (a nearby problem's optimum) the first step is the projection (1e-5, 0), leaving the
    flat coordinate exactly where it was; then the point is a KKT point."""
    x0 = np.array([1.0 - 1e-5, 0.3])
    warm = SQPWarmStart(hessian=np.eye(2), active=np.array([True]),
                        multipliers=np.array([1.0]), penalty=1.0)
    res = minimize_sqp(lambda x: float(x[0]), lambda x: np.array([1.0, 0.0]),
                       lambda x: np.array([x[0] - 1.0]), lambda x: np.array([[1.0, 0.0]]),
                       x0, warm_start=warm)
    assert res.converged and res.history[0]["restoration"] == 1
    assert res.x[1] == x0[1]
    assert res.x[0] == pytest.approx(1.0, abs=1e-12)
    # without the multiplier the start is not stationary: an ordinary SQP step instead
    plain = minimize_sqp(lambda x: float(x[0]), lambda x: np.array([1.0, 0.0]),
                         lambda x: np.array([x[0] - 1.0]), lambda x: np.array([[1.0, 0.0]]), x0)
    assert plain.converged and plain.history[0]["restoration"] == 0


def test_a_stale_large_matrix_is_restarted_not_taken_for_convergence():
    """min ½(x − 1)² from x = 0 with an inherited matrix 1e9: its step predicts a decrease
    below ``tolerance`` although ∇f = −1; the SQP restarts the matrix once and converges."""
    warm = SQPWarmStart(hessian=np.array([[1e9]]), active=np.zeros(1, dtype=bool),
                        multipliers=np.zeros(1), penalty=0.0)
    res = minimize_sqp(lambda x: 0.5 * float((x[0] - 1.0) ** 2), lambda x: x - 1.0,
                       lambda x: x + 10.0, lambda x: np.eye(1), np.zeros(1), warm_start=warm)
    assert res.converged, res.message
    assert res.x[0] == pytest.approx(1.0, abs=1e-6)


def test_inconsistent_linearisation_uses_the_elastic_qp():
    """Rows d ≥ 1 and −d ≥ 1 are inconsistent; the elastic QP relaxes both equally."""
    res = solve_qp(np.eye(1), np.zeros(1), np.array([[1.0], [-1.0]]), np.array([1.0, 1.0]))
    assert res.ok and res.elastic
    assert res.step[0] == pytest.approx(0.0, abs=1e-9)
    assert res.relaxation == pytest.approx(1.0, rel=1e-6)


def test_infeasible_problem_is_not_converged():
    """x ≥ 1 and x ≤ 0 cannot both hold: a verdict, not an exception."""
    res = minimize_sqp(lambda x: float(x @ x), lambda x: 2 * x,
                       lambda x: np.array([x[0] - 1.0, -x[0]]),
                       lambda x: np.array([[1.0], [-1.0]]), np.array([3.0]),
                       SQPSettings(max_iterations=30))
    assert not res.converged
    assert res.max_violation >= 0.5 - 1e-9


@pytest.mark.parametrize("key, value", [
    ("max_iterations", 0), ("max_iterations", 10**7), ("max_iterations", 2.5),
    ("tolerance", 0.0), ("tolerance", -1e-6), ("tolerance", 5.0), ("tolerance", math.nan),
    ("feasibility_tolerance", 0.0), ("kkt_tolerance", 1.0), ("kkt_tolerance", "1e-3"),
    ("screening_margin", 0.0), ("screening_margin", math.nan), ("screening_margin", True),
    ("max_line_search_steps", 0), ("max_line_search_steps", 1000),
    ("second_order_correction", 1), ("elastic_weight", 0.5),
])
def test_bad_settings_name_the_argument(key, value):
    with pytest.raises(ParameterError, match=rf"SQPSettings\({key}=\.\.\.\)"):
        SQPSettings(**{key: value})
