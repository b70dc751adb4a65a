"""Several predictive walkers on one deck (hsi_pin.coupling.solve_crowd).

Tiny problems (20 grid points, order 2, a 4.5 m deck, a few gait iterations):
these check the coupling's bookkeeping and physics, not the gait's optimum.
The walkers use the prescribed linear load-sharing law so that any start
(here Winter's initial guess) gives non-negative shares.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from hsi_pin import load_walker
from hsi_pin.bridge.beam import ModalBeam, MovingLoads
from hsi_pin.bridge.integrate import solve_newmark
from hsi_pin.coupling import (
    CouplingSettings,
    Pedestrian,
    bridge_response,
    rigid_optima,
    solve_coupled,
    solve_crowd,
)
from hsi_pin.errors import ParameterError
from hsi_pin.gait.optimise import SolverSettings, initial_guess, optimise_gait
from hsi_pin.gait.parameters import GaitParameters
from hsi_pin.gait.problem import GaitProblem, ProblemSettings

SETTINGS = ProblemSettings(grid_points=20)
GAIT = GaitParameters(fourier_order=2, load_sharing="linear")
FEW = SolverSettings(max_iterations=2)
ONCE = CouplingSettings(max_iterations=1, acceleration="none")
AT_START = CouplingSettings(tolerance=1e9)  # stops at iteration 0: the rigid gaits' crossing


@pytest.fixture(scope="module")
def walker():
    return load_walker()


@pytest.fixture(scope="module")
def start(walker) -> np.ndarray:
    problem = GaitProblem(walker, GAIT, SETTINGS)
    return initial_guess(problem.basis, walker)


def beam(n_modes: int = 2) -> ModalBeam:
    return ModalBeam.from_frequencies(length_m=4.5, frequencies_hz=(2.017, 8.076)[:n_modes],
                                      mass_per_length_kg_m=142.6, damping_ratios=0.05)


def test_crowd_of_one_is_the_single_walker_loop_exactly(walker, start) -> None:
    """One walker in a crowd of one = the fixed point written out by hand, bit for bit."""
    deck = beam()
    crowd = solve_crowd([Pedestrian(walker, GAIT)], deck, [start], SETTINGS, FEW, ONCE,
                        progress=None)
    single = solve_coupled(walker, GAIT, deck, start, SETTINGS, FEW, ONCE, progress=None)
    # the reference: rigid gait → a_g → one re-optimisation (ω = 1) → a_g
    plan = crowd.walkers[0].plan
    n = plan.cycles * SETTINGS.grid_points

    def make(a_g: np.ndarray) -> GaitProblem:
        return GaitProblem(walker, GAIT, SETTINGS, cycles=plan.cycles,
                           support_acceleration_m_s2=a_g, costed_cycles=plan.cycles_on_span)

    _, _, a_first, _ = bridge_response(make(np.zeros(n)), start, deck, True, 2.0)
    problem = make(a_first)
    gait = optimise_gait(problem, start, FEW, None, stage="bridge gait", screen=True)
    _, response, a_second, _ = bridge_response(problem, gait.coeffs, deck, True, 2.0)
    w = crowd.walkers[0]
    for got in (w, single):
        assert np.array_equal(got.a_g_used_m_s2, a_first)
        assert np.array_equal(got.a_g_produced_m_s2, a_second)
        assert np.array_equal(got.solution.coeffs, gait.coeffs)
    assert np.array_equal(crowd.response.y_m, response.y_m)
    assert np.array_equal(single.response.yddot_m_s2, response.yddot_m_s2)
    assert crowd.residual == single.residual == w.residual
    assert [h["energy_J"] for h in single.history] == [
        h["energy_by_walker_J"][0] for h in crowd.history]


def test_first_reoptimisation_starts_from_the_given_warm_start(walker, start) -> None:
    """``warm_starts`` reaches the first re-optimisation: the coupled loop's gait equals the
    same solve written out with that warm start, and differs from the one without."""
    deck = beam()
    rigid = optimise_gait(GaitProblem(walker, GAIT, SETTINGS), start, FEW, None)
    crowd = solve_crowd([Pedestrian(walker, GAIT)], deck, [rigid.coeffs], SETTINGS, FEW, ONCE,
                        progress=None, warm_starts=[rigid.warm_start])
    plan = crowd.walkers[0].plan
    n = plan.cycles * SETTINGS.grid_points

    def make(a_g: np.ndarray) -> GaitProblem:
        return GaitProblem(walker, GAIT, SETTINGS, cycles=plan.cycles,
                           support_acceleration_m_s2=a_g, costed_cycles=plan.cycles_on_span)

    _, _, a_first, _ = bridge_response(make(np.zeros(n)), rigid.coeffs, deck, True, 2.0)
    by_hand = optimise_gait(make(a_first), rigid.coeffs, FEW, None, stage="bridge gait",
                            screen=True, warm_start=rigid.warm_start)
    cold = optimise_gait(make(a_first), rigid.coeffs, FEW, None, stage="bridge gait",
                         screen=True)
    got = crowd.walkers[0].solution.coeffs
    assert np.array_equal(got, by_hand.coeffs)
    assert not np.array_equal(got, cold.coeffs)
    with pytest.raises(ParameterError, match="warm_starts"):
        solve_crowd([Pedestrian(walker, GAIT)], deck, [rigid.coeffs], SETTINGS, FEW, ONCE,
                    progress=None, warm_starts=[None, None])


def test_n_walkers_in_phase_without_mass_are_n_times_one(walker, start) -> None:
    """Linearity: N identical walkers at the same place and time, no carried mass."""
    deck = beam()
    one = solve_crowd([Pedestrian(walker, GAIT)], deck, [start], SETTINGS, FEW, AT_START,
                      carried_mass=False, progress=None)
    two = solve_crowd([Pedestrian(walker, GAIT)] * 2, deck, [start] * 2, SETTINGS, FEW,
                      AT_START, carried_mass=False, progress=None)
    scale = np.max(np.abs(one.response.yddot_m_s2))
    n_t = one.response.t_s.size
    assert np.max(np.abs(two.response.yddot_m_s2[:n_t] - 2 * one.response.yddot_m_s2)) < (
        1e-9 * 2 * scale)
    for w in two.walkers:  # each feels the whole crowd's deck motion under its feet
        assert np.allclose(w.a_g_produced_m_s2, 2 * one.walkers[0].a_g_produced_m_s2,
                           rtol=0, atol=1e-9 * 2 * np.max(np.abs(w.a_g_produced_m_s2)))


def test_n_walkers_in_phase_carry_n_masses(walker, start) -> None:
    """With carried mass: N walkers in phase = one body of N m_p under N times the forces."""
    deck = beam()
    two = solve_crowd([Pedestrian(walker, GAIT)] * 2, deck, [start] * 2, SETTINGS, FEW,
                      AT_START, progress=None)
    lo = two.walkers[0].loads
    heavy = MovingLoads(t_s=lo.t_s, x_m=lo.x_m, force_down_n=2 * lo.force_down_n,
                        carried_mass_kg=2 * lo.carried_mass_kg, mass_shares=lo.mass_shares)
    ref = solve_newmark(deck, heavy, float(two.response.t_s[-1]), substeps=4)
    scale = np.max(np.abs(ref.yddot_m_s2))
    n_t = ref.t_s.size
    # Σ m S Sᵀ = 2 m S Sᵀ; only the order of the floating-point operations differs
    assert np.max(np.abs(two.response.yddot_m_s2[:n_t] - ref.yddot_m_s2)) < 1e-9 * scale
    assert list(two.several.masses_kg) == [walker.total_mass_kg] * 2


def test_two_walkers_from_opposite_ends(walker, start) -> None:
    """Mirror images: the antisymmetric mode stays at rest, both feel the same a_g."""
    deck = beam()
    peds = [Pedestrian(walker, GAIT), Pedestrian(walker, GAIT, direction=-1)]
    both = solve_crowd(peds, deck, [start] * 2, SETTINGS, FEW, AT_START, progress=None)
    y = both.response.y_m
    assert np.max(np.abs(y[:, 1])) < 1e-9 * np.max(np.abs(y[:, 0]))
    a, b = (w.a_g_produced_m_s2 for w in both.walkers)
    assert np.allclose(a, b, rtol=0, atol=1e-9 * np.max(np.abs(a)))
    x_back = both.walkers[1].loads.x_m
    assert np.all(np.diff(np.nanmean(x_back, axis=1)[::20]) < 0)  # walking towards x = 0


def test_crowd_iteration_reports_per_walker_and_parallel_equals_sequential(walker, start) -> None:
    deck = beam()
    peds = [Pedestrian(walker, GAIT), Pedestrian(walker, GAIT, start_s=0.37, direction=-1)]
    seq = solve_crowd(peds, deck, [start] * 2, SETTINGS, FEW, ONCE, progress=None)
    with ThreadPoolExecutor(max_workers=2) as pool:
        par = solve_crowd(peds, deck, [start] * 2, SETTINGS, FEW, ONCE, progress=None,
                          executor=pool)
    for s, p in zip(seq.walkers, par.walkers, strict=True):
        assert np.array_equal(s.solution.coeffs, p.solution.coeffs)
        assert np.array_equal(s.a_g_produced_m_s2, p.a_g_produced_m_s2)
    h = seq.history[-1]
    assert len(h["residual_by_walker"]) == 2 and len(h["energy_by_walker_J"]) == 2
    # the overall residual is the worst walker's difference over the largest a_g
    assert seq.residual >= min(w.residual for w in seq.walkers) * min(
        np.max(np.abs(w.a_g_produced_m_s2)) for w in seq.walkers) / max(
        np.max(np.abs(w.a_g_produced_m_s2)) for w in seq.walkers)
    assert seq.walkers[1].loads.t_s[0] == pytest.approx(0.37)


def test_same_body_and_gait_share_one_rigid_optimum(walker) -> None:
    other = GaitParameters(fourier_order=2, load_sharing="linear", speed_m_s=1.3)
    peds = [Pedestrian(walker, GAIT), Pedestrian(walker, GAIT, start_s=1.0),
            Pedestrian(walker, other)]
    out = rigid_optima(peds, SETTINGS, SolverSettings(max_iterations=1), progress=None)
    assert out[0] is out[1] and out[2] is not out[0]


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"direction": 0}, "direction"),
    ({"start_s": -1.0}, "start_s"),
    ({"entry_m": float("nan")}, "entry_m"),
])
def test_bad_pedestrians_are_refused(walker, kwargs, match) -> None:
    with pytest.raises(ParameterError, match=match):
        Pedestrian(walker, GAIT, **kwargs)


def test_bad_crowd_calls_are_refused(walker, start) -> None:
    deck = beam()
    with pytest.raises(ParameterError, match="entry_m"):
        solve_crowd([Pedestrian(walker, GAIT, entry_m=5.0)], deck, [start], progress=None)
    with pytest.raises(ParameterError, match="rigid_coeffs"):
        solve_crowd([Pedestrian(walker, GAIT)] * 2, deck, [start], progress=None)
    with pytest.raises(ParameterError, match="method"):
        solve_crowd([Pedestrian(walker, GAIT)] * 2, deck, [start] * 2, method="rk45",
                    progress=None)


def test_convective_terms_for_walkers_are_small_but_present(walker, start) -> None:
    """The walker's load points are its centres of pressure, which move slowly along the feet:
    the convective terms change its deck response only a little (cf. +0.45 % for a point mass
    moving at 1.5 m/s, tests/test_crowd_bridge.py)."""
    deck = beam()
    plain = solve_crowd([Pedestrian(walker, GAIT)], deck, [start], SETTINGS, FEW, AT_START,
                        progress=None)
    full = solve_crowd([Pedestrian(walker, GAIT)], deck, [start], SETTINGS, FEW, AT_START,
                       progress=None, convective=True)
    a, b = plain.response.yddot_m_s2, full.response.yddot_m_s2
    change = np.max(np.abs(b - a)) / np.max(np.abs(a))
    assert 0.0 < change < 0.05


def test_a_stalled_loop_whose_a_g_climbs_is_reported_as_expanding() -> None:
    """The non-converged message names the climb of the peak a_g (coupling: 'When the fixed
    point expands'); a loop that merely stalls keeps the relaxation hint."""
    from hsi_pin.coupling import _stall_hint

    def history(peaks):
        return [{"peak_contact_acceleration_m_s2": p} for p in peaks]

    # the in-step pair's peaks under a constant relaxation of 0.3 (m/s², rigid gaits first)
    climbing = _stall_hint(history([2.93, 2.66, 2.41, 2.37, 2.60, 2.90, 3.29, 3.73]))
    assert "rose from 2.66 to 3.73 m/s^2" in climbing and "gain above one" in climbing
    assert "relaxation = 0.5" in _stall_hint(history([2.93, 2.66, 2.70, 2.68]))
    assert "relaxation = 0.5" in _stall_hint(history([1.0, 2.0]))
