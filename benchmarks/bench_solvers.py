"""Gait solvers side by side: our SQP (``hsi_pin.gait.sqp``) vs SLSQP vs ``trust-constr``.

Run by hand (not a test)::

    PYTHONPATH=. python benchmarks/bench_solvers.py [--repeat 3] [--trust-maxiter 300]
        [--no-trust] [--no-path] [--path-repeat 1] [--coupled]

The case: the default scenario (:class:`hsi_pin.app.scenario.Scenario`, the
paper's case; ``--grid-points`` changes its grid), one gait cycle on rigid ground, from
:func:`hsi_pin.gait.optimise.initial_guess` — on a grid denser than
``SolverSettings.coarse_grid_points``, from the optimum on that coarse grid, as
``optimise_gait(x0=None)`` starts. Every solver sees the same four
public methods of :class:`~hsi_pin.gait.problem.GaitProblem` (``objective``,
``objective_gradient``, ``constraint_values``, ``constraint_jacobian``) on the
grid rows, with exact derivatives:

* **sqp**: :func:`hsi_pin.gait.sqp.minimize_problem`, default settings,
  inside :func:`hsi_pin._threads.single_threaded`;
* **slsqp**: today's inner path, :func:`hsi_pin.gait.optimise.solve_on_rows`
  (SciPy SLSQP with the scenario's ``ftol`` and iteration cap, restarts);
* **trust-constr**: SciPy's, the rows as one ``NonlinearConstraint`` with its
  exact Jacobian (constraint Hessians by SciPy's default BFGS), iterations
  capped at ``--trust-maxiter``: if it stops at the cap its ratio is a lower
  bound and is printed as such.

Repeats alternate the solvers (sqp, slsqp, sqp, slsqp, …) so that machine
load drifts hit both; medians are printed with the ratios, and whether the
optimum is the same (E_m within 0.5 J, violation within the scenario's
feasibility tolerance).

``--no-path`` skips the whole ``optimise_gait`` (exchange method included)
with SLSQP vs with the SQP (``SolverSettings.method`` = "slsqp" / "sqp").
``--coupled`` also times the whole
coupled solve (``hsi_pin.coupling.solve_coupled``) both ways, with the SQP's
warm start carried between the coupling's re-optimisations (once each: a
coupled solve takes minutes on today's path).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import NonlinearConstraint, minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hsi_pin._threads import single_threaded
from hsi_pin.app.scenario import Scenario
from hsi_pin.gait.optimise import initial_guess, optimise_gait, solve_on_rows
from hsi_pin.gait.problem import GaitProblem
from hsi_pin.gait.sqp import minimize_problem

SAME_ENERGY_J = 0.5


GRID_POINTS: int | None = None
"""``--grid-points``: the cost grid (None: the scenario's default)."""
_COARSE_START: dict[int, np.ndarray] = {}


def _problem() -> tuple[Scenario, GaitProblem, np.ndarray]:
    """The default case on its grid, and the grid-rows comparison's start: Winter's gait,
    or on a grid denser than ``SolverSettings.coarse_grid_points`` the optimum on that
    coarse grid (what ``optimise_gait(x0=None)`` starts the dense solve from: from Winter's
    gait the dense problem's first QP is inconsistent), computed once."""
    sc = Scenario()
    if GRID_POINTS is not None:
        sc = dataclasses.replace(sc, problem=dataclasses.replace(sc.problem,
                                                                 grid_points=GRID_POINTS))
    walker = sc.load_walker()
    problem = GaitProblem(walker, sc.gait, sc.problem)
    x0 = initial_guess(problem.basis, walker)
    coarse = sc.solver.coarse_grid_points
    if sc.problem.grid_points > coarse:
        if coarse not in _COARSE_START:
            _COARSE_START[coarse] = optimise_gait(problem.regridded(coarse), x0, sc.solver,
                                                  progress=None).coeffs
        x0 = _COARSE_START[coarse]
    return sc, problem, x0


class Timed:
    """Time spent inside the problem's four public methods (the evaluations)."""

    METHODS = ("objective", "objective_gradient", "constraint_values", "constraint_jacobian")

    def __init__(self, problem: GaitProblem) -> None:
        self.seconds = 0.0
        for name in self.METHODS:
            setattr(problem, name, self._wrap(getattr(problem, name)))

    def _wrap(self, fn):
        def wrapper(x):
            t0 = time.perf_counter()
            try:
                return fn(x)
            finally:
                self.seconds += time.perf_counter() - t0

        return wrapper


def run_sqp(problem: GaitProblem, x0: np.ndarray) -> dict:
    timed = Timed(problem)
    t0 = time.perf_counter()
    with single_threaded():
        res = minimize_problem(problem, x0)
    wall = time.perf_counter() - t0
    return {"wall": wall, "iterations": res.iterations, "evaluations": res.evaluations,
            "x": res.x, "status": res.status, "kkt": res.kkt_residual,
            "in_problem": timed.seconds}


def run_slsqp(problem: GaitProblem, x0: np.ndarray, sc: Scenario) -> dict:
    timed = Timed(problem)
    t0 = time.perf_counter()
    x, nit, _, message, _, _ = solve_on_rows(problem, x0,
                                             dataclasses.replace(sc.solver, method="slsqp"))
    wall = time.perf_counter() - t0
    return {"wall": wall, "iterations": nit, "x": x, "status": message, "kkt": float("nan"),
            "in_problem": timed.seconds}


def run_trust(problem: GaitProblem, x0: np.ndarray, maxiter: int) -> dict:
    con = NonlinearConstraint(problem.constraint_values, 0.0, np.inf,
                              jac=problem.constraint_jacobian)
    t0 = time.perf_counter()
    res = minimize(problem.objective, x0, jac=problem.objective_gradient,
                   method="trust-constr", constraints=[con],
                   options={"maxiter": maxiter, "gtol": 1e-6, "xtol": 1e-10})
    wall = time.perf_counter() - t0
    return {"wall": wall, "iterations": int(res.nit), "x": res.x, "status": res.message,
            "capped": int(res.nit) >= maxiter, "kkt": float("nan")}


def describe(name: str, problem: GaitProblem, runs: list[dict]) -> dict:
    wall = statistics.median(r["wall"] for r in runs)
    last = runs[-1]
    energy = problem.energy_per_cycle_j(last["x"])
    violation = problem.max_violation(last["x"])
    walls = ", ".join(f"{r['wall']:.2f}" for r in runs)
    share = ""
    if "in_problem" in last:
        share = f"  in the problem {100 * last['in_problem'] / last['wall']:.0f} %"
    print(f"  {name:13s} wall {wall:7.2f} s (runs: {walls})  iterations {last['iterations']:4d}  "
          f"E_m {energy:9.3f} J  max violation {violation:.1e}{share}  [{last['status']}]")
    return {"wall": wall, "energy": energy, "violation": violation, **last}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--trust-maxiter", type=int, default=300)
    ap.add_argument("--no-trust", action="store_true")
    ap.add_argument("--no-path", action="store_true")
    ap.add_argument("--path-repeat", type=int, default=1,
                    help="repeats of the whole optimise_gait (minutes each on today's path)")
    ap.add_argument("--coupled", action="store_true")
    ap.add_argument("--grid-points", type=int, default=None,
                    help="cost grid per cycle (default: the scenario's)")
    args = ap.parse_args()
    global GRID_POINTS
    GRID_POINTS = args.grid_points
    sc, problem, x0 = _problem()
    feas = sc.solver.feasibility_tolerance
    print(f"numpy {np.__version__}, scipy {scipy.__version__}; {x0.size} coefficients, "
          f"{problem.constraint_values(x0).size} rows, {sc.problem.grid_points} grid points")

    start = ("Winter's gait" if sc.problem.grid_points <= sc.solver.coarse_grid_points else
             f"the {sc.solver.coarse_grid_points}-point optimum")
    print(f"\nrigid ground, grid rows only (same four methods, from {start}):")
    runs = {"sqp": [], "slsqp": []}
    for _ in range(args.repeat):
        _, problem, x0 = _problem()  # fresh caches for each run
        runs["sqp"].append(run_sqp(problem, x0))
        _, problem, x0 = _problem()
        runs["slsqp"].append(run_slsqp(problem, x0, sc))
    out = {k: describe(k, problem, v) for k, v in runs.items()}
    if not args.no_trust:
        _, problem, x0 = _problem()
        out["trust-constr"] = describe("trust-constr", problem,
                                       [run_trust(problem, x0, args.trust_maxiter)])
    sqp = out["sqp"]
    for other in [k for k in out if k != "sqp"]:
        o = out[other]
        ratio = o["wall"] / sqp["wall"]
        bound = " (lower bound: stopped at its iteration cap)" if o.get("capped") else ""
        same = (abs(o["energy"] - sqp["energy"]) <= SAME_ENERGY_J
                and max(o["violation"], sqp["violation"]) <= feas)
        print(f"  {other} / sqp: {ratio:.1f}x{bound}; same optimum (|dE_m| "
              f"{abs(o['energy'] - sqp['energy']):.3f} J <= {SAME_ENERGY_J}, violations <= "
              f"{feas:.0e}): {'yes' if same else 'NO'}")

    if not args.no_path:
        print("\nrigid ground, the whole optimise_gait as a run calls it (x0=None: Winter's gait, "
              "coarse grid first; exchange method included):")
        walls = {"today (SLSQP)": [], "with SQP": []}
        sols = {}
        for _ in range(args.path_repeat):
            for name in walls:
                _, problem, _ = _problem()
                method = "slsqp" if name.startswith("today") else "sqp"
                t0 = time.perf_counter()
                sol = optimise_gait(problem, None, dataclasses.replace(sc.solver, method=method),
                                    progress=None)
                walls[name].append(time.perf_counter() - t0)
                sols[name] = sol
        for name, w in walls.items():
            s = sols[name]
            print(f"  {name:14s} wall {statistics.median(w):7.2f} s (runs: "
                  f"{', '.join(f'{x:.2f}' for x in w)})  iterations {s.iterations:4d}  "
                  f"E_m {s.energy_j:9.3f} J  max violation {s.max_violation:.1e}  "
                  f"converged {s.converged}")
        ratio = statistics.median(walls["today (SLSQP)"]) / statistics.median(walls["with SQP"])
        d_e = abs(sols["today (SLSQP)"].energy_j - sols["with SQP"].energy_j)
        print(f"  today / with SQP: {ratio:.1f}x; |dE_m| {d_e:.3f} J")

    if args.coupled:
        from hsi_pin.coupling import solve_coupled

        print("\nthe whole coupled solve (rigid optimum, then the bridge), once each:")
        walls = {}
        results = {}
        for name in ("today (SLSQP)", "with SQP"):
            _, problem, _ = _problem()
            solver = dataclasses.replace(sc.solver, method="slsqp" if name.startswith("today")
                                         else "sqp")
            t0 = time.perf_counter()
            rigid = optimise_gait(problem, None, solver, progress=None)
            t_rigid = time.perf_counter() - t0
            # the coupling carries the SQP's warm start between its re-optimisations itself
            coupled = solve_coupled(
                problem.walker, sc.gait, sc.bridge.beam(), rigid.coeffs, sc.problem,
                solver, sc.coupling, carried_mass=sc.bridge.pedestrian_mass,
                free_vibration_s=sc.bridge.free_vibration_s, method=sc.bridge.integrator,
                progress=None, warm_start=rigid.warm_start)
            walls[name] = (time.perf_counter() - t0, t_rigid)
            results[name] = coupled
        for name, (total, t_rigid) in walls.items():
            c = results[name]
            print(f"  {name:14s} wall {total:7.2f} s (rigid {t_rigid:.2f} s)  coupling residual "
                  f"{c.residual:.1e}  E_m on the span {c.solution.energy_j:9.3f} J  "
                  f"converged {c.converged}")
        print(f"  today / with SQP: {walls['today (SLSQP)'][0] / walls['with SQP'][0]:.1f}x")


if __name__ == "__main__":
    main()
