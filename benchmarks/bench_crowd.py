"""Ten predictive walkers crossing the paper's beam, coupled: embedded Dask vs sequential.

Run by hand (not a test)::

    PYTHONPATH=. python benchmarks/bench_crowd.py [--walkers 10] [--grid-points N] \
        [--order 5] [--repeat 1] [--workers 2] [--max-iterations 8] [--relaxation 1.0] \
        [--acceleration aitken]

Every option defaults to the project's default (``ProblemSettings``,
``CouplingSettings``): the grid is today's default unless ``--grid-points`` is given.

The crowd: ``--walkers`` identical built-in walkers (80 kg, 1.75 m; one shared
rigid-ground optimum) entering at x = 0, 0.8 s apart, on the paper's beam
(Table 1 frequencies as Hz, m̄ = 142.6 kg/m, ζ = 5 %), the deck carrying
every walker's mass. The same coupled crowd is solved side by side in one
run: sequentially in this process, and with the per-walker re-optimisations
of each outer iteration on an embedded Dask LocalCluster (the study
command's executor, ``hsi_pin.study.runner.dask_client``), twice: as that
function makes it (``dask``: workers keep glibc's adaptive mmap threshold),
and with the glibc setting Dask's nanny puts in every worker
(``dask-nanny-malloc``: ``dask_client(adaptive_malloc=False)``, whose
docstring says why it matters).
It prints, for
each, the wall time of the coupled solve (median over ``--repeat``; the
rigid optimum is computed once, before, and timed apart; the cluster's start
is timed apart too), the outer iterations and the residual, and the ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from hsi_pin import load_walker
from hsi_pin.bridge.beam import ModalBeam
from hsi_pin.coupling import (
    ACCELERATIONS,
    CouplingSettings,
    Pedestrian,
    rigid_optima,
    solve_crowd,
)
from hsi_pin.gait.optimise import SolverSettings
from hsi_pin.gait.parameters import GaitParameters
from hsi_pin.gait.problem import ProblemSettings
from hsi_pin.study.runner import dask_client


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walkers", type=int, default=10)
    ap.add_argument("--grid-points", type=int, default=ProblemSettings().grid_points)
    ap.add_argument("--order", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-iterations", type=int, default=CouplingSettings().max_iterations)
    ap.add_argument("--relaxation", type=float, default=CouplingSettings().relaxation)
    ap.add_argument("--acceleration", default=CouplingSettings().acceleration,
                    choices=ACCELERATIONS)
    ap.add_argument("--gap-s", type=float, default=0.8)
    args = ap.parse_args()

    walker = load_walker()
    gait = GaitParameters(fourier_order=args.order, double_support_fraction=0.10)
    settings = ProblemSettings(grid_points=args.grid_points)
    solver = SolverSettings()
    beam = ModalBeam.from_frequencies(length_m=12.0, frequencies_hz=(2.017, 8.076, 18.152),
                                      mass_per_length_kg_m=142.6, damping_ratios=0.05)
    peds = [Pedestrian(walker, gait, start_s=j * args.gap_s) for j in range(args.walkers)]
    start = time.perf_counter()
    rigid = rigid_optima(peds, settings, solver, progress=None)
    print(f"{args.walkers} walkers, grid {args.grid_points}, order {args.order}; rigid optimum "
          f"(shared: {len({id(r) for r in rigid})}) {time.perf_counter() - start:.1f} s, "
          f"E_m {rigid[0].energy_j:.1f} J, converged {rigid[0].converged}")
    coupling = CouplingSettings(max_iterations=args.max_iterations, relaxation=args.relaxation,
                                acceleration=args.acceleration)
    print(f"coupling: relaxation {coupling.relaxation}, {coupling.acceleration}, at most "
          f"{coupling.max_iterations} iterations, tolerance {coupling.tolerance:g}")
    coeffs = [r.coeffs for r in rigid]

    def solve(executor=None):
        t0 = time.perf_counter()
        crowd = solve_crowd(peds, beam, coeffs, settings, solver, coupling, progress=None,
                            executor=executor, warm_starts=[r.warm_start for r in rigid])
        return time.perf_counter() - t0, crowd

    walls: dict[str, list[float]] = {}
    last = {}
    for _ in range(args.repeat):
        wall, last["sequential"] = solve()
        walls.setdefault("sequential", []).append(wall)
    # the cluster as the study runner makes it (workers keep glibc's adaptive mmap
    # threshold), and with Dask's own MALLOC_TRIM_THRESHOLD_ in every worker's environment,
    # which fixes that threshold at 128 KiB, so that every temporary array above it is
    # mapped and unmapped anew (page faults; dask_client's docstring)
    variants = [("dask", True), ("dask-nanny-malloc", False)]
    for name, adaptive in variants:
        os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)  # a previous cluster's nanny set it here
        t0 = time.perf_counter()
        with dask_client(args.workers, adaptive_malloc=adaptive) as (client, info):
            print(f"cluster {name}: {info.kind}, {info.workers} workers, started in "
                  f"{time.perf_counter() - t0:.1f} s")
            for _ in range(args.repeat):
                wall, last[name] = solve(client)
                walls.setdefault(name, []).append(wall)
    for name, crowd in last.items():
        med = statistics.median(walls[name])
        peak = max(abs(a).max() for a in [crowd.response.acceleration_m_s2(6.0)])
        print(f"{name:11s} median {med:7.1f} s over {args.repeat}; outer iterations "
              f"{len(crowd.history) - 1}; residual {crowd.residual:.2e}; converged "
              f"{crowd.converged}; peak midspan acceleration {peak:.3f} m/s^2")
        print(f"{'':11s} residual history "
              + " ".join(f"{h['residual']:.2e}" for h in crowd.history)
              + "; gait iterations " + " ".join(str(h["gait_iterations"]) for h in crowd.history))
    seq = statistics.median(walls["sequential"])
    for name, _ in variants:
        print(f"ratio sequential / {name}: {seq / statistics.median(walls[name]):.2f}")


if __name__ == "__main__":
    main()
