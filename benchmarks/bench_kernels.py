"""What numba-compiled kernels would buy on the hottest pure-NumPy paths (issue 10).

Run by hand (not a test; numba is not a dependency of hsi_pin, install it yourself)::

    PYTHONPATH=. python benchmarks/bench_kernels.py [--repeat 21] [--samples 3]

It runs the default scenario's rigid ``optimise_gait`` and its coupled solve once,
recording the real inputs of three kernels on the way (hooks that only record):

* ``Jet.__mul__``: every call counted by kind and shape (jet × jet, jet × array,
  jet × scalar, value-only), a few real operands kept per shape;
* ``_newmark_march``: the bridge's Newmark time loop, every call's arguments;
* the chain-rule ``np.einsum`` of ``GaitProblem._cycle_dynamics`` (RNEA and point
  Jacobians times the Fourier maps), counted and kept per subscripts and shapes.

Then, on those inputs, it times the current NumPy code against an ``@njit``
equivalent side by side (median of ``--repeat`` runs, each over the kept
samples), prints the first call (compile) time separately, the max abs
difference between the two results, and the saving projected onto each solve as
calls × (NumPy − numba). Without numba it prints one line and exits 0.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

try:
    import numba
    from numba import njit
except ImportError:  # pragma: no cover - depends on the environment
    numba = None

from hsi_pin.app.scenario import Scenario
from hsi_pin.bridge import integrate
from hsi_pin.coupling import solve_coupled
from hsi_pin.gait import jet as jet_module
from hsi_pin.gait.jet import Jet
from hsi_pin.gait.optimise import initial_guess, optimise_gait
from hsi_pin.gait.problem import GaitProblem

CHAIN = ("kim,kmc->kic", "kij,kjc->kic")  # the chain-rule contractions of _cycle_dynamics


# ---------------------------------------------------------------------------
# capture
# ---------------------------------------------------------------------------


class Recorder:
    """Counts and keeps real operands of the three kernels while the library runs."""

    def __init__(self, samples: int) -> None:
        self.samples = samples
        self.mul_count: Counter = Counter()
        self.mul_kept: dict = defaultdict(list)
        self.einsum_count: Counter = Counter()
        self.einsum_kept: dict = defaultdict(list)
        self.newmark: list = []

    def install(self):
        original_mul = Jet.__mul__
        original_einsum = np.einsum
        original_march = integrate._newmark_march
        rec = self

        def mul(a, b):
            if isinstance(b, Jet):
                kind = "jet*jet" if a.jac is not None and b.jac is not None else "value-only"
            elif np.ndim(b):
                kind = "jet*array" if a.jac is not None else "value-only"
            else:
                kind = "jet*scalar" if a.jac is not None else "value-only"
            key = (kind, a.val.shape[0], None if a.jac is None else a.jac.shape[1])
            rec.mul_count[key] += 1
            if kind != "value-only" and len(rec.mul_kept[key]) < rec.samples:
                rec.mul_kept[key].append((a, b))
            return original_mul(a, b)

        def einsum(subscripts, *operands, **kwargs):
            if subscripts in CHAIN and len(operands) == 2 and not kwargs:
                key = (subscripts, operands[0].shape, operands[1].shape)
                rec.einsum_count[key] += 1
                if len(rec.einsum_kept[key]) < rec.samples:
                    rec.einsum_kept[key].append(tuple(np.array(o) for o in operands))
            return original_einsum(subscripts, *operands, **kwargs)

        def march(*args, **kwargs):
            rec.newmark.append((args, kwargs))
            return original_march(*args, **kwargs)

        Jet.__mul__ = Jet.__rmul__ = mul
        np.einsum = einsum
        integrate._newmark_march = march

        def uninstall() -> None:
            Jet.__mul__ = Jet.__rmul__ = original_mul
            np.einsum = original_einsum
            integrate._newmark_march = original_march

        return uninstall

    def snapshot(self) -> tuple[Counter, Counter, int]:
        return Counter(self.mul_count), Counter(self.einsum_count), len(self.newmark)


def capture(samples: int) -> tuple[Recorder, dict]:
    """Run the default rigid and coupled solves with the recorder installed."""
    sc = Scenario()
    rec = Recorder(samples)
    uninstall = rec.install()
    stages = {}
    try:
        walker = sc.load_walker()
        problem = GaitProblem(walker, sc.gait, sc.problem)
        t0 = time.perf_counter()
        rigid = optimise_gait(problem, None, sc.solver, progress=None)
        stages["rigid"] = (time.perf_counter() - t0, rec.snapshot(), rigid.iterations)
        t0 = time.perf_counter()
        solve_coupled(problem.walker, sc.gait, sc.bridge.beam(), rigid.coeffs, sc.problem,
                      sc.solver, sc.coupling, carried_mass=sc.bridge.pedestrian_mass,
                      free_vibration_s=sc.bridge.free_vibration_s, method=sc.bridge.integrator,
                      progress=None, warm_start=rigid.warm_start)
        wall = time.perf_counter() - t0
    finally:
        uninstall()
    total = rec.snapshot()
    before = stages["rigid"][1]
    stages["coupled"] = (wall, (total[0] - before[0], total[1] - before[1],
                                total[2] - before[2]), None)
    return rec, stages


# ---------------------------------------------------------------------------
# numba kernels (compiled lazily, only when numba is there)
# ---------------------------------------------------------------------------


def build_kernels() -> dict[str, Callable]:
    @njit
    def mul_jj(av, aj, bv, bj):
        n, m = aj.shape
        val = np.empty(n)
        jac = np.empty((n, m))
        for i in range(n):
            x, y = av[i], bv[i]
            val[i] = x * y
            for c in range(m):
                jac[i, c] = aj[i, c] * y + bj[i, c] * x
        return val, jac

    @njit
    def mul_ja(av, aj, b):
        n, m = aj.shape
        val = np.empty(n)
        jac = np.empty((n, m))
        for i in range(n):
            y = b[i]
            val[i] = av[i] * y
            for c in range(m):
                jac[i, c] = aj[i, c] * y
        return val, jac

    @njit
    def mul_js(av, aj, b):
        n, m = aj.shape
        val = np.empty(n)
        jac = np.empty((n, m))
        for i in range(n):
            val[i] = av[i] * b
            for c in range(m):
                jac[i, c] = aj[i, c] * b
        return val, jac

    @njit
    def chain(a, b):  # "kim,kmc->kic"
        n, p, q = a.shape
        m = b.shape[2]
        out = np.zeros((n, p, m))
        for k in range(n):
            for i in range(p):
                for j in range(q):
                    x = a[k, i, j]
                    if x != 0.0:
                        for c in range(m):
                            out[k, i, c] += x * b[k, j, c]
        return out

    @njit
    def rank1_solve(diag, mass, s, rhs, out):
        num = 0.0
        den = 0.0
        for i in range(diag.size):
            out[i] = rhs[i] / diag[i]
            num += s[i] * out[i]
            den += s[i] * s[i] / diag[i]
        coef = mass * num / (1.0 + mass * den)
        for i in range(diag.size):
            out[i] -= coef * s[i] / diag[i]

    @njit
    def newmark(t, m_diag, c_diag, k_diag, p, mass, s, y0, v0):
        n = m_diag.size
        n_t = t.size
        y = np.empty((n_t, n))
        v = np.empty((n_t, n))
        a = np.empty((n_t, n))
        rhs = np.empty(n)
        d = np.empty(n)
        for i in range(n):
            y[0, i] = y0[i]
            v[0, i] = v0[i]
            rhs[i] = p[0, i] - c_diag[i] * v0[i] - k_diag[i] * y0[i]
        rank1_solve(m_diag, mass, s[0], rhs, a[0])
        yp = np.empty(n)
        vp = np.empty(n)
        for j in range(n_t - 1):
            dt = t[j + 1] - t[j]
            for i in range(n):
                d[i] = m_diag[i] + 0.5 * dt * c_diag[i] + 0.25 * dt * dt * k_diag[i]
                yp[i] = y[j, i] + dt * v[j, i] + 0.25 * dt * dt * a[j, i]
                vp[i] = v[j, i] + 0.5 * dt * a[j, i]
                rhs[i] = p[j + 1, i] - k_diag[i] * yp[i] - c_diag[i] * vp[i]
            rank1_solve(d, mass, s[j + 1], rhs, a[j + 1])
            for i in range(n):
                y[j + 1, i] = yp[i] + 0.25 * dt * dt * a[j + 1, i]
                v[j + 1, i] = vp[i] + 0.5 * dt * a[j + 1, i]
        return y, v, a

    return {"mul_jj": mul_jj, "mul_ja": mul_ja, "mul_js": mul_js, "chain": chain,
            "newmark": newmark}


# ---------------------------------------------------------------------------
# timing
# ---------------------------------------------------------------------------


def paired_medians(fn_a: Callable[[], object], fn_b: Callable[[], object],
                   repeat: int) -> tuple[float, float]:
    """Medians of ``fn_a`` and ``fn_b`` timed in alternation (a busy machine slows both alike)."""
    fn_a()  # warm-up
    fn_b()
    ta, tb = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn_a()
        t1 = time.perf_counter()
        fn_b()
        t2 = time.perf_counter()
        ta.append(t1 - t0)
        tb.append(t2 - t1)
    return statistics.median(ta), statistics.median(tb)


def first_call(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def max_diff(a, b) -> float:
    return max(float(np.max(np.abs(np.asarray(x) - np.asarray(y))))
               for x, y in zip(a, b, strict=True))


@dataclasses.dataclass
class Row:
    kernel: str
    shape: str
    numpy_s: float  # per call
    numba_s: float
    compile_s: float
    diff: float
    calls: dict  # stage -> calls


def jet_rows(rec: Recorder, stages: dict, k: dict, repeat: int) -> list[Row]:
    rows = []
    original = jet_module.Jet.__mul__
    for key, kept in rec.mul_kept.items():
        kind = key[0]
        kernel = {"jet*jet": k["mul_jj"], "jet*array": k["mul_ja"], "jet*scalar": k["mul_js"]}[kind]

        def args(a, b, kind=kind):
            if kind == "jet*jet":
                return a.val, a.jac, b.val, b.jac
            if kind == "jet*array":
                return a.val, a.jac, np.ascontiguousarray(np.broadcast_to(
                    np.asarray(b, dtype=float), a.val.shape))
            return a.val, a.jac, float(b)

        packed = [args(a, b) for a, b in kept]
        compile_s = first_call(lambda packed=packed, kernel=kernel: [kernel(*p) for p in packed])

        def run_numpy(kept=kept):
            for a, b in kept:
                original(a, b)

        def run_numba(packed=packed, kernel=kernel):  # the Jet wrapper included
            for p in packed:
                Jet(*kernel(*p))

        diff = max(max_diff((original(a, b).val, original(a, b).jac), kernel(*p))
                   for (a, b), p in zip(kept, packed, strict=True))
        n = len(kept)
        t_np, t_nb = paired_medians(run_numpy, run_numba, repeat)
        rows.append(Row(f"Jet.__mul__ {kind}", f"N={key[1]}, nc={key[2]}", t_np / n, t_nb / n,
                        compile_s, diff, {s: v[1][0][key] for s, v in stages.items()}))
    return rows


def einsum_rows(rec: Recorder, stages: dict, k: dict, repeat: int) -> list[Row]:
    rows = []
    for key, kept in rec.einsum_kept.items():
        sub = key[0]
        compile_s = first_call(lambda kept=kept: [k["chain"](a, b) for a, b in kept])

        def run_numpy(kept=kept, sub=sub):
            for a, b in kept:
                np.einsum(sub, a, b)

        def run_numba(kept=kept):
            for a, b in kept:
                k["chain"](a, b)

        diff = max(max_diff([np.einsum(sub, a, b)], [k["chain"](a, b)]) for a, b in kept)
        n = len(kept)
        t_np, t_nb = paired_medians(run_numpy, run_numba, repeat)
        rows.append(Row(f"einsum {sub}", f"{key[1]}x{key[2]}", t_np / n, t_nb / n,
                        compile_s, diff, {s: v[1][1][key] for s, v in stages.items()}))
    return rows


def newmark_rows(rec: Recorder, stages: dict, k: dict, repeat: int) -> list[Row]:
    original = integrate._newmark_march
    rows = []
    groups: dict = defaultdict(list)
    for args, kwargs in rec.newmark:
        t, m_diag, c_diag, k_diag, p, mass, s, y0, v0 = args[:9]
        added = args[9] if len(args) > 9 else kwargs.get("added")
        if added is not None:
            continue  # the default case has no added matrices
        loaded = s is not None and mass > 0.0
        groups["loaded" if loaded else "free"].append((args, kwargs))
    for label, calls in groups.items():
        kept = calls[: max(rec.samples, 1)]
        packed = []
        for args, _ in kept:
            t, m_diag, c_diag, k_diag, p, mass, s, y0, v0 = args[:9]
            s_arr = np.zeros_like(p) if s is None or mass == 0.0 else np.ascontiguousarray(s)
            packed.append((t, m_diag, c_diag, k_diag, np.ascontiguousarray(p),
                           float(mass) if s is not None else 0.0, s_arr, y0, v0))
        compile_s = first_call(lambda packed=packed: [k["newmark"](*p) for p in packed])

        def run_numpy(kept=kept):
            for args, kwargs in kept:
                original(*args, **kwargs)

        def run_numba(packed=packed):
            for p in packed:
                k["newmark"](*p)

        diff = 0.0
        for (args, kwargs), p in zip(kept, packed, strict=True):
            ref = original(*args, **kwargs)
            got = k["newmark"](*p)
            diff = max(diff, max(float(np.max(np.abs(r - g)) / max(np.max(np.abs(r)), 1e-300))
                                 for r, g in zip(ref, got, strict=True)))
        n = len(kept)
        nt = kept[0][0][0].size
        per_stage = {"rigid": 0, "coupled": len(calls)}
        t_np, t_nb = paired_medians(run_numpy, run_numba, repeat)
        rows.append(Row(f"_newmark_march ({label})", f"{nt} steps, {kept[0][0][1].size} modes",
                        t_np / n, t_nb / n, compile_s, diff, per_stage))
    return rows


def pinocchio_loop(repeat: int) -> tuple[int, float, float]:
    """Reference, not compilable: the per-sample ``computeRNEADerivatives`` loop of one rigid
    evaluation (the default grid's phases at the initial guess), without and with the copies
    of ``tau``, ``dtau_dq``, ``dtau_dv`` and ``M`` that ``_cycle_dynamics`` makes."""
    import pinocchio as pin

    sc = Scenario()
    problem = GaitProblem(sc.load_walker(), sc.gait, sc.problem)
    samples = problem._grid
    coeffs = initial_guess(problem.basis, problem.walker)
    per = samples.phases_s.size
    q, v, a = (samples.maps[i] @ coeffs + samples.offsets[i] for i in range(3))
    model, data = problem.walker.model, problem.walker.model.createData()
    nq = q.shape[1]
    dtau = np.zeros((per, nq, 3 * nq))

    def bare():
        for k in range(per):
            pin.computeRNEADerivatives(model, data, q[k], v[k], a[k])

    def copies():
        for k in range(per):
            pin.computeRNEADerivatives(model, data, q[k], v[k], a[k])
            dtau[k, :, 0] = data.tau
            dtau[k, :, :nq] = data.dtau_dq
            dtau[k, :, nq:2 * nq] = data.dtau_dv
            dtau[k, :, 2 * nq:] = data.M

    t_bare, t_copies = paired_medians(bare, copies, repeat)
    return per, t_bare, t_copies


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=21)
    parser.add_argument("--samples", type=int, default=3,
                        help="real operands kept per kernel shape (default 3)")
    parser.add_argument("--detail", action="store_true", help="one line per kernel shape")
    args = parser.parse_args(argv)
    if numba is None:
        print("numba is not importable: nothing to compare (pip install numba to run this)")
        return

    print(f"numba {numba.__version__}, numpy {np.__version__}, {os.cpu_count()} CPU(s), "
          f"median of {args.repeat} alternated repeats")
    rec, stages = capture(args.samples)
    for name, (wall, _, its) in stages.items():
        extra = f", {its} iterations" if its is not None else ""
        print(f"captured on the default scenario: {name} solve {wall:.2f} s (hooks on){extra}")
    kernels = build_kernels()
    rows = (jet_rows(rec, stages, kernels, args.repeat)
            + einsum_rows(rec, stages, kernels, args.repeat)
            + newmark_rows(rec, stages, kernels, args.repeat))
    rows.sort(key=lambda r: -(r.numpy_s * sum(r.calls.values())))

    if args.detail:
        print()
        print(f"{'kernel':28s} {'shape':34s} {'numpy':>10s} {'numba':>10s} {'ratio':>6s} "
              f"{'max|diff|':>9s} {'calls r/c':>10s}")
        for r in rows:
            calls = f"{r.calls.get('rigid', 0)}/{r.calls.get('coupled', 0)}"
            print(f"{r.kernel:28s} {r.shape:34s} {r.numpy_s * 1e6:8.1f}us "
                  f"{r.numba_s * 1e6:8.1f}us {r.numpy_s / r.numba_s:5.1f}x {r.diff:9.1e} "
                  f"{calls:>10s}")

    # per family and stage: time in NumPy, in numba (numba only where it wins), calls
    family = {"Jet.__mul__": "Jet.__mul__ (all kinds)", "einsum": "chain-rule einsum",
              "_newmark_march": "_newmark_march"}
    agg: dict = defaultdict(lambda: defaultdict(lambda: [0, 0.0, 0.0]))
    compile_s: Counter = Counter()
    diffs: dict = defaultdict(float)
    for r in rows:
        fam = family[r.kernel.split()[0]]
        compile_s[fam] += r.compile_s
        diffs[fam] = max(diffs[fam], r.diff)
        for stage, n in r.calls.items():
            cell = agg[fam][stage]
            cell[0] += n
            cell[1] += n * r.numpy_s
            cell[2] += n * min(r.numpy_s, r.numba_s)
    print()
    print("per solve: calls, time in the kernel with NumPy -> with numba (numba only on the "
          "shapes where it wins)")
    print(f"{'kernel':26s} {'rigid solve':>30s} {'coupled solve':>30s} {'compile':>8s} "
          f"{'max|diff|':>9s}")
    saving: Counter = Counter()
    for fam in family.values():
        cells = []
        for stage in ("rigid", "coupled"):
            n, t_np, t_nb = agg[fam][stage]
            saving[stage] += t_np - t_nb
            ratio = f"{t_np / t_nb:4.1f}x" if t_nb > 0 else "  - "
            cells.append(f"{n:6d} {t_np:6.3f} -> {t_nb:6.3f} s {ratio}")
        print(f"{fam:26s} {cells[0]:>30s} {cells[1]:>30s} {compile_s[fam]:7.2f}s "
              f"{diffs[fam]:9.1e}")
    print("(max|diff|: absolute for the products, relative to each output's peak for Newmark)")
    for stage in ("rigid", "coupled"):
        wall = stages[stage][0]
        print(f"{stage}: numba would save {saving[stage]:.2f} s of the {wall:.2f} s solve "
              f"({100 * saving[stage] / wall:.0f} %)")
    per, t_bare, t_copies = pinocchio_loop(args.repeat)
    print(f"reference (not compiled): {per} computeRNEADerivatives per evaluation "
          f"{t_bare * 1e3:.2f} ms bare, {t_copies * 1e3:.2f} ms with the data copies")
    print(f"first-call compile of all kernels: {sum(compile_s.values()):.1f} s per process "
          f"(numba's cache=True would make it a one-off)")


if __name__ == "__main__":
    main()
