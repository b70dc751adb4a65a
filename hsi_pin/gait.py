"""Gait parameters, gait events and the Fourier kinematics of the walker.

Gait events (the convention used everywhere)
--------------------------------------------
The gait cycle (stride) starts at **left heel strike** and lasts
``T = 2 / pacing_hz`` (two steps). With ``d`` the double-support fraction of
the cycle at each transfer:

====================  ==============
left heel strike       0
right toe off          d T
right heel strike      T / 2
left toe off           (1/2 + d) T
====================  ==============

so each foot is in stance for (1/2 + d) T. Within a stance the foot first
rolls on its heel, is flat from ``foot_flat_fraction`` to
``heel_off_fraction`` of the stance, then rolls on its toe (metatarsal head)
until toe off.

Kinematics
----------
Every absolute segment angle (about +y, see :mod:`hsi_pin.anthropometry`) is a
Fourier series in the cycle frequency ω = 2π/T (paper eq. 1),
θ(t) = a₀ + Σₙ aₙ cos nωt + bₙ sin nωt, n = 1..order. The base (HAT frame
origin, the hip) moves as x = V t + Fourier series without constant (the
constant is a gauge: the ground is level and uniform) and z = Fourier series.
In the symmetric gait the right leg is the left leg half a cycle later, and
the HAT angle and the hip's x and z repeat every half cycle (only even
harmonics). The map from the coefficient vector to q, v, a is affine and
exact: velocities and accelerations are the analytic derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._checks import is_integer, is_real
from .errors import ScenarioError
from .walker import JOINTS, SIDES, PlanarBody


@dataclass(frozen=True)
class GaitParameters:
    """What the walker is asked to do.

    Attributes
    ----------
    speed_m_s : float
        Mean walking speed V.
    pacing_hz : float
        Step frequency (steps per second); the cycle lasts 2 / pacing_hz.
    double_support_fraction : float
        Fraction of the cycle spent in double support at *each* transfer
        (the cycle has two). The paper's Figure 2 timing is 0.17.
    foot_flat_fraction, heel_off_fraction : float
        Fractions of a stance at which the foot becomes flat and the heel
        rises. Defaults after Winter's normal gait (foot flat ≈ 8 % and heel
        off ≈ 34 % of a 60 % stance).
    fourier_order : int
        Highest harmonic of the cycle frequency (paper: 5).
    symmetric : bool
        Right leg = left leg half a cycle later (paper's Table 3 assumption).
    load_sharing : {"linear", "ren2008"}
        How the ground reaction is split between the feet in double support:
        the paper's linear ramp D(t), or the smooth transition of Ren et al.
        (2008), J. Biomech. 41:2750.
    friction_coefficient : float
        Static friction coefficient μ between sole and deck. 0.6: a
        conservative value for shoes on dry concrete, well above the
        0.17–0.30 required coefficient of friction measured in level walking
        (Redfern et al. 2001, Ergonomics 44:1138).
    """

    speed_m_s: float = 1.5
    pacing_hz: float = 2.0
    double_support_fraction: float = 0.17
    foot_flat_fraction: float = 0.13
    heel_off_fraction: float = 0.57
    fourier_order: int = 5
    symmetric: bool = True
    load_sharing: str = "linear"
    friction_coefficient: float = 0.6

    def __post_init__(self) -> None:
        checks = {
            "speed_m_s": (self.speed_m_s, 0.0, 3.0, "walking speeds above 3 m/s are runs"),
            "pacing_hz": (self.pacing_hz, 0.5, 3.5, "walking pacing frequencies"),
            "double_support_fraction": (self.double_support_fraction, 0.0, 0.5,
                                        "each of the two transfers"),
            "friction_coefficient": (self.friction_coefficient, 0.0, 5.0, "a friction coefficient"),
        }
        for key, (value, lo, hi, why) in checks.items():
            if not (is_real(value) and lo < value < hi):
                raise ScenarioError(f"gait.{key} = {value!r} is outside ({lo}, {hi}) ({why})")
        if not 0.0 <= self.foot_flat_fraction <= self.heel_off_fraction <= 1.0:
            raise ScenarioError(
                "gait: need 0 <= foot_flat_fraction <= heel_off_fraction <= 1, got "
                f"{self.foot_flat_fraction!r} and {self.heel_off_fraction!r}"
            )
        if not (is_integer(self.fourier_order) and 1 <= self.fourier_order <= 20):
            raise ScenarioError(f"gait.fourier_order = {self.fourier_order!r}; expected an "
                                "integer from 1 to 20")
        if self.load_sharing not in ("linear", "ren2008"):
            raise ScenarioError(f"gait.load_sharing = {self.load_sharing!r}; expected "
                                "'linear' or 'ren2008'")

    @property
    def cycle_s(self) -> float:
        """Gait cycle (stride) period T, s."""
        return 2.0 / self.pacing_hz

    @property
    def omega_rad_s(self) -> float:
        """Cycle circular frequency 2π/T, rad/s."""
        return 2.0 * math.pi / self.cycle_s

    @property
    def stride_m(self) -> float:
        """Stride length V T (two steps), m."""
        return self.speed_m_s * self.cycle_s

    @property
    def stance_fraction(self) -> float:
        """Fraction of the cycle a foot is on the ground, 1/2 + d."""
        return 0.5 + self.double_support_fraction

    def events(self) -> dict[str, float]:
        """Gait event times in one cycle, s (see the module docstring)."""
        t, d = self.cycle_s, self.double_support_fraction
        return {
            "heel_strike_l": 0.0,
            "toe_off_r": d * t,
            "heel_strike_r": 0.5 * t,
            "toe_off_l": (0.5 + d) * t,
        }


# --------------------------------------------------------------------------
# Fourier basis
# --------------------------------------------------------------------------


def harmonics(order: int, half_periodic: bool) -> np.ndarray:
    """Harmonic numbers kept in a series: 1..order, or the even ones for half-periodic signals."""
    n = np.arange(1, order + 1)
    return n[n % 2 == 0] if half_periodic else n


def fourier_basis(
    t_s: np.ndarray, omega_rad_s: float, n: np.ndarray, constant: bool, derivative: int
) -> np.ndarray:
    """Basis functions (and their time derivatives) of a truncated Fourier series.

    Columns: [1 if ``constant``], cos(n₁ωt), sin(n₁ωt), cos(n₂ωt), ...

    Returns
    -------
    ndarray, shape (len(t_s), ncol)
    """
    t_s = np.asarray(t_s, dtype=float)
    phase = np.outer(t_s, n * omega_rad_s)
    w = n * omega_rad_s
    # d^k/dt^k cos = w^k cos(x + kπ/2), same for sin
    shift = derivative * math.pi / 2
    cols = np.empty((t_s.size, 2 * n.size))
    cols[:, 0::2] = w**derivative * np.cos(phase + shift)
    cols[:, 1::2] = w**derivative * np.sin(phase + shift)
    if constant:
        const = np.full((t_s.size, 1), 1.0 if derivative == 0 else 0.0)
        cols = np.hstack([const, cols])
    return cols


SERIES = ("base_x", "base_z", "hat",
          *(f"{seg}_{side}" for side in SIDES for seg in ("thigh", "shank", "foot")))
"""The trajectories that are Fourier series: base offsets and absolute segment angles."""


@dataclass(frozen=True)
class GaitBasis:
    """Layout of the coefficient vector and the affine map coefficients → q, v, a.

    Attributes
    ----------
    gait : GaitParameters
    body : PlanarBody
        Supplies the q layout and the joints' axis signs and pitch offsets.
    """

    gait: GaitParameters
    body: PlanarBody

    @cached_property
    def layout(self) -> dict[str, tuple[slice, np.ndarray, bool]]:
        """Series name → (slice into the coefficient vector, harmonics, has constant).

        In the symmetric gait the right-leg series have no coefficients of
        their own (empty slice): they are the left ones half a cycle later.
        """
        order, sym = self.gait.fourier_order, self.gait.symmetric
        out: dict[str, tuple[slice, np.ndarray, bool]] = {}
        start = 0
        for name in SERIES:
            if sym and name.endswith("_r"):
                out[name] = (slice(start, start), harmonics(order, False), True)
                continue
            half = sym and name in ("base_x", "base_z", "hat")
            n = harmonics(order, half)
            constant = name != "base_x"
            size = 2 * n.size + int(constant)
            out[name] = (slice(start, start + size), n, constant)
            start += size
        return out

    @property
    def size(self) -> int:
        """Number of coefficients (optimisation variables)."""
        return max(s.stop for s, _, _ in self.layout.values())

    def series_matrix(self, name: str, t_s: np.ndarray, derivative: int) -> np.ndarray:
        """(len(t), size) matrix giving the series ``name`` (or a derivative) at t."""
        sl, n, constant = self.layout[name]
        out = np.zeros((np.size(t_s), self.size))
        if self.gait.symmetric and name.endswith("_r"):
            left = name[:-1] + "l"
            return self.series_matrix(left, np.asarray(t_s) - 0.5 * self.gait.cycle_s, derivative)
        out[:, sl] = fourier_basis(t_s, self.gait.omega_rad_s, n, constant, derivative)
        return out

    def kinematics_maps(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Affine maps to q, v, a at times t.

        Returns
        -------
        maps : ndarray, shape (3, N, nq, size)
            ``maps[k] @ c`` is q, v, a (k = 0, 1, 2) minus ``offsets[k]``.
        offsets : ndarray, shape (3, N, nq)
            The part independent of the coefficients (x = V t).
        """
        t_s = np.asarray(t_s, dtype=float)
        qi = self.body.q_index
        nq = len(qi)
        maps = np.zeros((3, t_s.size, nq, self.size))
        offsets = np.zeros((3, t_s.size, nq))
        offsets[0, :, qi["base_x"]] = self.gait.speed_m_s * t_s
        offsets[1, :, qi["base_x"]] = self.gait.speed_m_s
        for k in range(3):
            series = {name: self.series_matrix(name, t_s, k) for name in SERIES}
            maps[k, :, qi["base_x"]] = series["base_x"]
            maps[k, :, qi["base_z"]] = series["base_z"]
            maps[k, :, qi["base_pitch"]] = series["hat"]
            for jname in JOINTS:
                joint = self.body.joints[jname]
                # absolute child = absolute parent + pitch offset + sign * q
                rel = series[joint.child] - series[joint.parent]
                maps[k, :, qi[jname]] = joint.axis_sign * rel
                if k == 0:
                    offsets[0, :, qi[jname]] = -joint.axis_sign * joint.pitch_offset_rad
        return maps, offsets

    def evaluate(self, coeffs: np.ndarray, t_s: np.ndarray) -> tuple[np.ndarray, ...]:
        """q, v, a (each (N, nq)) at times t for a coefficient vector."""
        maps, offsets = self.kinematics_maps(t_s)
        return tuple(maps[k] @ coeffs + offsets[k] for k in range(3))

    def fit(self, name: str, t_s: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Least-squares coefficients of one series (its own slice) for sampled values."""
        _, n, constant = self.layout[name]
        basis = fourier_basis(t_s, self.gait.omega_rad_s, n, constant, 0)
        coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
        return coef

    def describe(self, coeffs: np.ndarray) -> dict[str, dict[str, object]]:
        """Coefficients per series with their meaning, for ``coefficients.json``."""
        out: dict[str, dict[str, object]] = {}
        for name, (sl, n, constant) in self.layout.items():
            if self.gait.symmetric and name.endswith("_r"):
                out[name] = {"same_as": name[:-1] + "l", "phase_shift_cycles": 0.5}
                continue
            c = coeffs[sl]
            entry: dict[str, object] = {
                "unit": "m" if name.startswith("base") else "rad",
                "harmonics": n.tolist(),
            }
            if constant:
                entry["a0"] = float(c[0])
                c = c[1:]
            entry["a"] = c[0::2].tolist()
            entry["b"] = c[1::2].tolist()
            out[name] = entry
        return out


def check_walkable(gait: GaitParameters, leg_length_m: float) -> None:
    """Reject speeds and step lengths the walker cannot walk, before any computation.

    Two limits, both physical: the Froude number V²/(g·l) must stay below 1
    (above it gravity cannot hold the body on the arc of a stiff stance leg:
    walking turns into running; humans change gait near 0.5; Alexander 1989,
    Physiol. Rev. 69:1199), and the step V/f_p must be shorter than √2 leg
    lengths (longer would need the legs more than 90° apart at double
    support).

    Raises
    ------
    ScenarioError
        Naming ``gait.speed_m_s`` (and ``gait.pacing_hz``) and the limit.
    """
    froude = gait.speed_m_s**2 / (9.81 * leg_length_m)
    if froude >= 1.0:
        raise ScenarioError(
            f"gait.speed_m_s = {gait.speed_m_s!r} cannot be walked by this walker: Froude "
            f"number V^2/(g l) = {froude:.2f} >= 1 with leg length l = {leg_length_m:.3f} m "
            f"(walking needs V < {math.sqrt(9.81 * leg_length_m):.2f} m/s)")
    step = gait.speed_m_s / gait.pacing_hz
    if step >= math.sqrt(2.0) * leg_length_m:
        raise ScenarioError(
            f"gait.speed_m_s = {gait.speed_m_s!r} at gait.pacing_hz = {gait.pacing_hz!r} means "
            f"steps of {step:.2f} m, beyond sqrt(2) leg lengths "
            f"({math.sqrt(2.0) * leg_length_m:.2f} m): raise the pacing or lower the speed")
