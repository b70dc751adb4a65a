"""Rows that hold in continuous time, the lever-arm split, and the contact/limit settings.

Physics against physics:

* off-grid evaluation: rows at constraint points between a grid's nodes equal
  the rows of a denser grid at the same times (two different sample sets,
  one formula; a_g interpolated the same way) — 1e-9 in the rows' units;
* a standing walker (static pose) has its centres of pressure under its
  centre of mass: in single support the foot's CoP is x_COM, in double
  support the share-weighted CoPs are x_COM and each foot's force acts on
  its own sole point — 1e-9 m (double-precision sums of forces ~1e3 N);
* a converged solution holds its rows on the solver's check grid and on an
  independent grid that is not a multiple of the cost grid's nodes; the
  verdict refuses a node-only optimum whose dense check fails;
* bad contact or limit parameters get one line naming the argument (and
  the scenario file's key).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hsi_pin.app.scenario import scenario_from_dict
from hsi_pin.body.dynamics import kinematics
from hsi_pin.body.walker import SIDES
from hsi_pin.errors import ParameterError, ScenarioError
from hsi_pin.gait.optimise import SolverSettings, exchange_points, initial_guess, optimise_gait
from hsi_pin.gait.parameters import GaitParameters
from hsi_pin.gait.problem import PASSIVE_GROUND, GaitProblem, ProblemSettings


def test_rows_between_nodes_equal_rows_of_a_denser_grid(walker):
    rng = np.random.default_rng(4)
    per = 40
    a_g = np.sin(2 * np.pi * 2.0 * np.arange(2 * per) / per) + 0.1 * rng.normal(size=2 * per)
    gait = GaitParameters(symmetric=False)
    coarse = GaitProblem(walker, gait, ProblemSettings(grid_points=per), cycles=2,
                         support_acceleration_m_s2=a_g)
    dense = coarse.refined(4)
    c = initial_guess(coarse.basis, walker) + rng.normal(0.0, 0.01, coarse.basis.size)
    g_dense = dense.constraint_values(c)
    # every family at three dense nodes that are not coarse nodes
    times = dense.t_s[[5, 47, 130]]
    points = {b.name: times for b in dense.blocks}
    with_points = coarse.with_constraint_points(points)
    g = with_points.constraint_values(c)
    # the nodes' rows first, then the points', then the passive-ground rows (per cycle)
    g_coarse = coarse.constraint_values(c)
    passive = [b.rows for b in coarse.blocks if b.name == PASSIVE_GROUND]
    n_nodes = passive[0].start if passive else g_coarse.size
    n_points = g.size - g_coarse.size  # the constraint points' rows, between the two
    assert n_points > 0
    np.testing.assert_array_equal(g[:n_nodes], g_coarse[:n_nodes])
    np.testing.assert_array_equal(g[n_nodes + n_points:], g_coarse[n_nodes:])
    compared = 0
    for k in range(n_nodes, n_nodes + n_points):
        name, t = with_points.row_family[k], with_points.row_times_s[k]
        match = np.flatnonzero((dense.row_family == name) & np.isclose(dense.row_times_s, t))
        assert match.size == 1, (name, t)
        assert g[k] == pytest.approx(g_dense[match[0]], abs=1e-9), (name, t)
        compared += 1
    assert compared >= 60
    # the Jacobian rows too
    jac = with_points.constraint_jacobian(c)[n_nodes:]
    assert np.all(np.isfinite(jac)) and jac.shape[1] == coarse.basis.size


def standing(walker, load_sharing: str) -> tuple[GaitProblem, np.ndarray]:
    """A walker standing still in its zero pose (speed 1e-9 m/s: the basis needs V > 0)."""
    gait = GaitParameters(speed_m_s=1e-9, load_sharing=load_sharing)
    p = GaitProblem(walker, gait, ProblemSettings(grid_points=40))
    c = np.zeros(p.basis.size)
    lowest = min(kinematics(walker, np.zeros(walker.nq))[pt][0, 1]
                 for pt in ("heel_l", "toe_l"))
    c[p.basis.layout["base_z"][0].start] = -lowest  # soles on the ground
    return p, c


@pytest.mark.parametrize("law", ["lever_arm", "linear", "ren2008"])
def test_standing_walker_has_its_centres_of_pressure_under_its_com(walker, law):
    p, c = standing(walker, law)
    ev = p.evaluate(c)
    com_x = kinematics(walker, ev.q)["com"][:, 0]
    fz = ev.wrench[1].val
    np.testing.assert_allclose(fz, p.weight_n, rtol=1e-12)
    np.testing.assert_allclose(ev.wrench[0].val, 0.0, atol=1e-9)
    weighted = sum(ev.cop_moment[s].val for s in SIDES) / fz
    np.testing.assert_allclose(weighted, com_x, rtol=0, atol=1e-9)
    for side in SIDES:
        single = p.schedules[side].stance & ~(p.schedules[side].leading
                                              | p.schedules[side].trailing)
        np.testing.assert_allclose(ev.centre_of_pressure_m(side)[single], com_x[single],
                                   rtol=0, atol=1e-9)
    if law == "lever_arm":
        # double support: the trailing foot's force at its toe, the leading foot's at
        # its heel, shares from the lever arms: s_trail = (x_COM − x_heel)/(x_toe − x_heel)
        heel = ev.points["heel_l"][0].val
        toe = ev.points["toe_l"][0].val
        for side in SIDES:
            sch = p.schedules[side]
            cop = ev.centre_of_pressure_m(side)
            np.testing.assert_allclose(cop[sch.leading], heel[sch.leading], atol=1e-9)
            np.testing.assert_allclose(cop[sch.trailing], toe[sch.trailing], atol=1e-9)
            share = ev.vertical_share(side)
            expected = (com_x - heel) / (toe - heel)
            np.testing.assert_allclose(share[sch.trailing], expected[sch.trailing], atol=1e-9)
            assert np.all((share >= 0) & (share <= 1))
        # standing satisfies the split's force rows (its CoP rows follow the walking
        # schedule's heel/flat/toe patches, which standing flat-footed does not)
        g = p.constraint_values(c)
        for b in p.blocks:
            if b.name.startswith(("vertical GRF", "friction")):
                assert g[b.rows].min() >= -1e-12, b.name


@pytest.fixture(scope="module")
def coarse_solution(walker):
    gait = GaitParameters(double_support_fraction=0.10)
    p = GaitProblem(walker, gait, ProblemSettings(grid_points=50))
    return p, optimise_gait(p, initial_guess(p.basis, walker), progress=None)


@pytest.mark.slow
def test_converged_solution_holds_on_dense_recheck(walker, coarse_solution):
    p, s = coarse_solution
    settings = SolverSettings()
    assert s.converged, s.message
    tol = settings.feasibility_tolerance
    assert s.fine_max_violation <= tol
    # an independent problem on the check grid, built afresh
    check = GaitProblem(walker, p.gait, ProblemSettings(grid_points=50 * 4))
    assert check.max_violation(s.coeffs) == pytest.approx(s.fine_max_violation, abs=1e-12)
    assert s.fine_energy_j == pytest.approx(check.energy_per_cycle_j(s.coeffs), rel=1e-12)
    # and on a grid whose nodes are mostly off the cost grid's and the check grid's:
    # between check points a row can dip by at most the check step's curvature,
    # a few tolerances
    odd = GaitProblem(walker, p.gait, ProblemSettings(grid_points=2 * 71))
    assert odd.max_violation(s.coeffs) <= 20 * tol
    # constraint points were needed and lie between the nodes
    times = np.concatenate(list(s.constraint_points.values()))
    assert times.size > 0
    off = np.abs(times / p.dt_s - np.round(times / p.dt_s)) > 1e-6
    assert off.mean() > 0.9


@pytest.mark.slow
def test_node_only_optimum_is_refused_when_it_breaks_rows_between_nodes(walker):
    gait = GaitParameters(double_support_fraction=0.10)
    p = GaitProblem(walker, gait, ProblemSettings(grid_points=50))
    s = optimise_gait(p, initial_guess(p.basis, walker), SolverSettings(exchange_rounds=0),
                      progress=None)
    # the cheaper node-only optimum exploits the gaps: its dense check fails
    assert s.max_violation <= SolverSettings().feasibility_tolerance
    assert s.fine_max_violation > SolverSettings().feasibility_tolerance
    assert not s.converged
    assert "between the grid nodes" in s.message


def test_exchange_points_are_local_minima_between_nodes(walker):
    p = GaitProblem(walker, GaitParameters(), ProblemSettings(grid_points=40))
    dense = p.refined(4)
    c = initial_guess(p.basis, walker)
    new = exchange_points(dense, c, p.dt_s, margin=1e-3)
    assert new
    g = dense.constraint_values(c)
    for name, times in new.items():
        rows = np.flatnonzero(dense.row_family == name)
        for t in times:
            assert abs(t / p.dt_s - round(t / p.dt_s)) > 1e-6  # not a cost node
            # the nearest check-grid sample of the family is below the margin
            k = rows[np.argmin(np.abs(dense.row_times_s[rows] - t))]
            assert g[k] < 1e-3
            assert abs(dense.row_times_s[k] - t) <= dense.dt_s * 1.001  # or beside an event


# --------------------------------------------------------------------------
# bad parameters: one line naming the argument (and the key)


@pytest.mark.parametrize(
    ("kwargs", "argument", "words"),
    [
        ({"segment_limits_rad": {"hat": (0.3, 0.1)}}, "segment_limits_rad", "lower < upper"),
        ({"segment_limits_rad": {"hat": (0.1, 0.5)}}, "segment_limits_rad", "standing"),
        ({"segment_limits_rad": {"neck": (-1.0, 1.0)}}, "segment_limits_rad", "mapping"),
        ({"joint_limits_rad": {"knee": (0.2, 2.0)}}, "joint_limits_rad", "standing"),
        ({"joint_limits_rad": {"hip": (1.0, -1.0)}}, "joint_limits_rad", "lower < upper"),
        ({"joint_limits_rad": {"hip": (-1.0, math.inf)}}, "joint_limits_rad", "finite"),
        ({"cop_margin_m": 0.0}, "cop_margin_m", "positive"),
        ({"contact_band_m": -0.001}, "contact_band_m", "positive"),
        ({"swing_clearance_m": 0.0}, "swing_clearance_m", "positive"),
    ],
)
def test_bad_contact_and_limit_settings_name_the_argument(kwargs, argument, words):
    with pytest.raises(ParameterError) as info:
        ProblemSettings(**kwargs)
    message = str(info.value)
    assert info.value.argument == argument
    assert argument in message and words in message
    assert "\n" not in message


@pytest.mark.parametrize(
    ("table", "text", "key"),
    [
        ("problem", {"cop_margin_m": 0.0}, "problem.cop_margin_m = 0.0"),
        ("problem", {"contact_band_m": -0.002}, "problem.contact_band_m = -0.002"),
        ("solver", {"check_grid_factor": 1}, "solver.check_grid_factor = 1"),
        ("gait", {"load_sharing": "rigid_rocker"}, "gait.load_sharing = \"rigid_rocker\""),
        ("problem", {"segment_limits_rad": {"hat": [0.1, 0.5]}},
         "problem.segment_limits_rad = { hat = [0.1, 0.5] }; expected hat: limits that contain "
         "standing"),
        ("problem", {"segment_limits_rad": {"foot": [0.5, -0.1]}},
         "problem.segment_limits_rad = { foot = [0.5, -0.1] }; expected foot: lower < upper"),
        ("problem", {"segment_limits_rad": {"foot": [0.5]}},
         "problem.segment_limits_rad = {'foot': [0.5]}; expected a table of [lower, upper]"),
    ],
)
def test_scenario_names_the_key_of_bad_contact_settings(table, text, key):
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict({table: text}, "my.toml")
    assert str(info.value).startswith(f"my.toml: {key}")


def test_default_split_is_the_lever_arm():
    assert GaitParameters().load_sharing == "lever_arm"
    with pytest.raises(ParameterError, match="lever_arm"):
        GaitParameters(load_sharing="rocker")
