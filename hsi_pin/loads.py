"""Design-code pedestrian load models on the bridge interface.

Every model here describes one pedestrian crossing a beam at constant speed,
entering at ``x = x0_m`` (default the left support) at ``t = 0``, and produces a
:class:`hsi_pin.bridge.MovingLoads` that the bridge solvers accept. Forces
follow the bridge convention: ``force_down_n`` is the force on the deck,
positive downward.

* :class:`MovingConstantForce` – the weight ``G = m g`` moving over the span.
* :class:`MovingFourierForce` – ``G [1 + Σ_i α_i sin(2π i f_p t − φ_i)]`` with
  the dynamic load factors (DLFs) of Bachmann & Ammann (1987), Young (2001) or
  ISO 10137 (2007).
* :class:`SpringMassDamperPedestrian` with :func:`solve_smd_crossing` – a
  moving spring–mass–damper (SMD) that interacts with the deck, so it cannot be
  written as precomputed loads; the coupled beam + SMD equations are solved
  together.

SI units throughout: s, m, kg, N, Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from hsi_pin._checks import positive_finite
from hsi_pin.bridge import BeamResponse, ModalBeam, MovingLoads
from hsi_pin.errors import BridgeError

__all__ = [
    "STANDARD_GRAVITY_M_S2",
    "MovingConstantForce",
    "MovingFourierForce",
    "SmdCrossing",
    "SpringMassDamperPedestrian",
    "bachmann_ammann_dlfs",
    "iso_10137_dlfs",
    "solve_smd_crossing",
    "young_2001_dlfs",
]

FloatArray = NDArray[np.float64]

#: Acceleration of gravity used by default, m/s².
STANDARD_GRAVITY_M_S2 = 9.81


def _time_grid(t_s: ArrayLike) -> FloatArray:
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise BridgeError(f"t_s must be a 1-D array of at least 2 times, got shape {np.shape(t_s)}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise BridgeError("t_s must be finite and strictly increasing")
    return t


def _speed(speed_m_s: float) -> float:
    v = float(speed_m_s)
    if not math.isfinite(v) or v < 0.0:
        raise BridgeError(f"speed_m_s must be finite and >= 0 (0 = standing), got {speed_m_s!r}")
    return v


# ---------------------------------------------------------------------------
# dynamic load factors
# ---------------------------------------------------------------------------


def bachmann_ammann_dlfs() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """DLFs and phases of Bachmann & Ammann (1987) for walking at about 2 Hz.

    Bachmann, H. & Ammann, W. (1987), *Vibrations in Structures Induced by Man
    and Machines*, IABSE Structural Engineering Documents 3e: α₁ = 0.4,
    α₂ = α₃ = 0.1, with the phase angles φ₁ = 0, φ₂ = φ₃ = π/2 as commonly used
    with them. Bachmann & Ammann give α₁ = 0.4 for f_p ≈ 2.0 Hz (rising to
    about 0.5 at 2.4 Hz); the set is used here as a constant.

    Returns
    -------
    dlfs, phases_rad : tuple of float
        Harmonics 1–3.
    """
    return (0.4, 0.1, 0.1), (0.0, 0.5 * math.pi, 0.5 * math.pi)


def young_2001_dlfs(pacing_frequency_hz: float) -> tuple[float, ...]:
    """DLFs of harmonics 1–4 after Young (2001).

    Young, P. (2001), "Improved floor vibration prediction methodologies",
    Arup Vibration Seminar. Reading used here: each DLF is a function of the
    *harmonic* frequency ``f = i f_p`` of harmonic ``i``::

        α₁ = 0.41 (f − 0.95), at most 0.56      f = f_p
        α₂ = 0.069 + 0.0056 f                   f = 2 f_p
        α₃ = 0.033 + 0.0064 f                   f = 3 f_p
        α₄ = 0.013 + 0.0065 f                   f = 4 f_p

    valid for pacing frequencies 1–2.8 Hz (harmonic ``i`` over ``i``·(1–2.8) Hz).
    The 0.56 cap on α₁ belongs to the published formula (it binds above
    f_p ≈ 2.32 Hz). Young gives amplitudes only; phases are a separate choice
    (zero by default in :meth:`MovingFourierForce.young_2001`).

    Parameters
    ----------
    pacing_frequency_hz : float
        Step frequency f_p in Hz, 1 ≤ f_p ≤ 2.8.
    """
    fp = positive_finite("pacing_frequency_hz", pacing_frequency_hz, BridgeError)
    if not 1.0 <= fp <= 2.8:
        raise BridgeError(
            f"pacing_frequency_hz for Young (2001) DLFs must lie in [1.0, 2.8] Hz, got {fp}"
        )
    return (
        min(0.41 * (fp - 0.95), 0.56),
        0.069 + 0.0056 * (2.0 * fp),
        0.033 + 0.0064 * (3.0 * fp),
        0.013 + 0.0065 * (4.0 * fp),
    )


def iso_10137_dlfs(pacing_frequency_hz: float) -> tuple[float, ...]:
    """DLFs of harmonics 1–5 for walking after ISO 10137 (2007), Annex A.

    ISO 10137:2007, *Bases for design of structures — Serviceability of
    buildings and walkways against vibrations*, Annex A (Table A.1), as
    reproduced in secondary sources (the standard itself was not consulted):
    α₁ = 0.37 (f_p − 1.0) for 1.2 ≤ f_p ≤ 2.4 Hz, α₂ = 0.1, α₃ = α₄ = α₅ =
    0.06. Not sure: the frequency ranges quoted for harmonics 2–5 and whether
    the standard states phase angles (none are used here by default).

    Parameters
    ----------
    pacing_frequency_hz : float
        Step frequency f_p in Hz, 1.2 ≤ f_p ≤ 2.4.
    """
    fp = positive_finite("pacing_frequency_hz", pacing_frequency_hz, BridgeError)
    if not 1.2 <= fp <= 2.4:
        raise BridgeError(
            f"pacing_frequency_hz for ISO 10137 DLFs must lie in [1.2, 2.4] Hz, got {fp}"
        )
    return (0.37 * (fp - 1.0), 0.1, 0.06, 0.06, 0.06)


# ---------------------------------------------------------------------------
# moving-force models
# ---------------------------------------------------------------------------


class _MovingPointForce:
    """Shared crossing logic: one load point moving at constant speed."""

    mass_kg: float
    gravity_m_s2: float

    @property
    def weight_n(self) -> float:
        """Static weight ``G = m g`` in N."""
        return self.mass_kg * self.gravity_m_s2

    def force_down_n(self, t_s: ArrayLike) -> FloatArray:  # pragma: no cover - abstract
        raise NotImplementedError

    def moving_loads(
        self,
        t_s: ArrayLike,
        speed_m_s: float,
        *,
        x0_m: float = 0.0,
        carry_mass: bool = False,
    ) -> MovingLoads:
        """The crossing as a load history.

        Parameters
        ----------
        t_s : array_like, shape (N,)
            Time grid in s.
        speed_m_s : float
            Walking speed in m/s (≥ 0; 0 stands still at ``x0_m``).
        x0_m : float
            Position at ``t = 0`` in m (0 = the left support).
        carry_mass : bool
            If true, the body mass rides on the load point as the bridge's
            carried mass (share 1), so the deck also feels its inertia.

        Returns
        -------
        MovingLoads
            One load point, ``x = x0_m + speed_m_s t``.
        """
        t = _time_grid(t_s)
        v = _speed(speed_m_s)
        x = float(x0_m) + v * t
        return MovingLoads(
            t_s=t,
            x_m=x[:, None],
            force_down_n=self.force_down_n(t)[:, None],
            carried_mass_kg=self.mass_kg if carry_mass else 0.0,
            mass_shares=np.ones((t.size, 1)) if carry_mass else None,
        )


@dataclass(frozen=True)
class MovingConstantForce(_MovingPointForce):
    """The pedestrian's weight ``G = m g`` as a constant moving force.

    Parameters
    ----------
    mass_kg : float
        Body mass in kg.
    gravity_m_s2 : float
        Acceleration of gravity in m/s².
    """

    mass_kg: float = 80.0
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2

    def __post_init__(self) -> None:
        positive_finite("mass_kg", self.mass_kg, BridgeError)
        positive_finite("gravity_m_s2", self.gravity_m_s2, BridgeError)

    def force_down_n(self, t_s: ArrayLike) -> FloatArray:
        """Force on the deck in N (downward) at times ``t_s``: always ``G``."""
        return np.full(np.shape(t_s), self.weight_n)


@dataclass(frozen=True)
class MovingFourierForce(_MovingPointForce):
    """Periodic walking force ``G [1 + Σ_i α_i sin(2π i f_p t − φ_i)]``.

    Parameters
    ----------
    mass_kg : float
        Body mass in kg (``G = m g``).
    pacing_frequency_hz : float
        Step frequency f_p in Hz.
    dlfs : tuple of float
        Dynamic load factors α_i of harmonics 1, 2, ... (each ≥ 0).
    phases_rad : tuple of float
        Phase lags φ_i in rad, one per DLF.
    gravity_m_s2 : float
        Acceleration of gravity in m/s².
    source : str
        Where the DLFs come from (for reports).
    """

    mass_kg: float
    pacing_frequency_hz: float
    dlfs: tuple[float, ...]
    phases_rad: tuple[float, ...]
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    source: str = ""

    def __post_init__(self) -> None:
        positive_finite("mass_kg", self.mass_kg, BridgeError)
        positive_finite("pacing_frequency_hz", self.pacing_frequency_hz, BridgeError)
        positive_finite("gravity_m_s2", self.gravity_m_s2, BridgeError)
        dlfs = tuple(float(a) for a in self.dlfs)
        phases = tuple(float(p) for p in self.phases_rad)
        if len(phases) != len(dlfs):
            raise BridgeError(
                f"phases_rad must have one entry per DLF ({len(dlfs)}), got {len(phases)}"
            )
        for i, a in enumerate(dlfs):
            if not math.isfinite(a) or a < 0.0:
                raise BridgeError(f"dlfs[{i}] must be finite and >= 0, got {a}")
        for i, p in enumerate(phases):
            if not math.isfinite(p):
                raise BridgeError(f"phases_rad[{i}] must be finite, got {p}")
        object.__setattr__(self, "dlfs", dlfs)
        object.__setattr__(self, "phases_rad", phases)

    @classmethod
    def bachmann_ammann(
        cls, mass_kg: float = 80.0, pacing_frequency_hz: float = 2.0
    ) -> MovingFourierForce:
        """Bachmann & Ammann (1987) DLFs 0.4/0.1/0.1, phases 0, π/2, π/2."""
        dlfs, phases = bachmann_ammann_dlfs()
        return cls(mass_kg, pacing_frequency_hz, dlfs, phases, source="Bachmann & Ammann 1987")

    @classmethod
    def young_2001(
        cls, mass_kg: float = 80.0, pacing_frequency_hz: float = 2.0
    ) -> MovingFourierForce:
        """Young (2001) DLFs of harmonics 1–4 (:func:`young_2001_dlfs`), zero phases."""
        dlfs = young_2001_dlfs(pacing_frequency_hz)
        return cls(mass_kg, pacing_frequency_hz, dlfs, (0.0,) * len(dlfs), source="Young 2001")

    @classmethod
    def iso_10137(
        cls, mass_kg: float = 80.0, pacing_frequency_hz: float = 2.0
    ) -> MovingFourierForce:
        """ISO 10137 (2007) Annex A DLFs of harmonics 1–5 (:func:`iso_10137_dlfs`), zero phases."""
        dlfs = iso_10137_dlfs(pacing_frequency_hz)
        return cls(mass_kg, pacing_frequency_hz, dlfs, (0.0,) * len(dlfs), source="ISO 10137:2007")

    def dynamic_force_down_n(self, t_s: ArrayLike) -> FloatArray:
        """The harmonic part ``G Σ_i α_i sin(2π i f_p t − φ_i)`` in N (downward)."""
        t = np.asarray(t_s, dtype=float)
        i = np.arange(1, len(self.dlfs) + 1)
        arg = 2.0 * np.pi * self.pacing_frequency_hz * t[..., None] * i - np.asarray(
            self.phases_rad
        )
        return self.weight_n * np.sum(np.asarray(self.dlfs) * np.sin(arg), axis=-1)

    def force_down_n(self, t_s: ArrayLike) -> FloatArray:
        """Total force on the deck in N (downward) at times ``t_s``."""
        return self.weight_n + self.dynamic_force_down_n(t_s)


# ---------------------------------------------------------------------------
# spring-mass-damper pedestrian
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SpringMassDamperPedestrian:
    """A walking pedestrian as a moving spring–mass–damper on the deck.

    The body's weight reaches the deck through a spring ``k = m_h ω_h²`` and a
    damper ``c = 2 ζ_h m_h ω_h`` in parallel; the body (modal mass m_h) moves
    vertically by ``z`` from its static position. An optional walking force is
    applied to the deck at the contact point on top of the SMD, the usual
    combination in the SMD literature: on a rigid deck the SMD stays still
    and the deck sees exactly ``G + F_walk(t)``. The force on the deck is
    therefore (downward)::

        F = m g + F_walk(t) − k (z − w_c) − c (ż − ẇ_c),

    with ``w_c`` the deck displacement under the moving contact point.

    Defaults follow the ranges quoted in the project NOTES after Shahabpoor,
    Pavic & Racic (2016, 2017): f_h ≈ 2.75–3 Hz, ζ_h ≈ 0.3, human modal mass
    equal to the body mass (those papers were not re-checked here).

    Parameters
    ----------
    mass_kg : float
        Body mass in kg (gives the weight).
    frequency_hz : float
        SMD natural frequency f_h in Hz.
    damping_ratio : float
        SMD damping ratio ζ_h, in [0, 1).
    modal_mass_kg : float or None
        SMD (human modal) mass m_h in kg; ``None`` takes the body mass.
    walking_force : MovingFourierForce or None
        Its harmonic part drives the deck at the contact point (its static part
        is not used again: the weight is ``mass_kg g``).
    gravity_m_s2 : float
        Acceleration of gravity in m/s².
    """

    mass_kg: float = 80.0
    frequency_hz: float = 2.75
    damping_ratio: float = 0.3
    modal_mass_kg: float | None = None
    walking_force: MovingFourierForce | None = None
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2

    def __post_init__(self) -> None:
        positive_finite("mass_kg", self.mass_kg, BridgeError)
        positive_finite("frequency_hz", self.frequency_hz, BridgeError)
        positive_finite("gravity_m_s2", self.gravity_m_s2, BridgeError)
        z = float(self.damping_ratio)
        if not math.isfinite(z) or not 0.0 <= z < 1.0:
            raise BridgeError(f"damping_ratio must lie in [0, 1), got {self.damping_ratio!r}")
        if self.modal_mass_kg is not None:
            positive_finite("modal_mass_kg", self.modal_mass_kg, BridgeError)

    @property
    def smd_mass_kg(self) -> float:
        """The SMD's moving mass m_h in kg."""
        return float(self.mass_kg if self.modal_mass_kg is None else self.modal_mass_kg)

    @property
    def stiffness_n_m(self) -> float:
        """SMD spring stiffness ``k = m_h (2π f_h)²`` in N/m."""
        return self.smd_mass_kg * (2.0 * np.pi * self.frequency_hz) ** 2

    @property
    def damping_n_s_m(self) -> float:
        """SMD damping ``c = 2 ζ_h m_h (2π f_h)`` in N s/m."""
        return 2.0 * self.damping_ratio * self.smd_mass_kg * 2.0 * np.pi * self.frequency_hz

    def walking_force_down_n(self, t_s: ArrayLike) -> FloatArray:
        """The driving (harmonic) force in N at times ``t_s``; zero without one."""
        if self.walking_force is None:
            return np.zeros(np.shape(t_s))
        return self.walking_force.dynamic_force_down_n(t_s)


@dataclass(frozen=True, eq=False)
class SmdCrossing:
    """Result of :func:`solve_smd_crossing`.

    Attributes
    ----------
    response : BeamResponse
        The beam's modal response on the crossing samples followed by the
        free-vibration samples.
    t_s : ndarray, shape (N,)
        The crossing samples in s (the pedestrian is on the grid here).
    x_m : ndarray, shape (N,)
        Contact point position in m.
    body_displacement_m, body_velocity_m_s : ndarray, shape (N,)
        SMD displacement z (upward, from its static position) and velocity.
    contact_force_down_n : ndarray, shape (N,)
        Force on the deck in N (downward).
    """

    response: BeamResponse
    t_s: FloatArray
    x_m: FloatArray
    body_displacement_m: FloatArray
    body_velocity_m_s: FloatArray
    contact_force_down_n: FloatArray

    def moving_loads(self) -> MovingLoads:
        """The computed contact force as a load history (no carried mass).

        Feeding it to a bridge solver reproduces :attr:`response` up to the
        interpolation of the force between samples.
        """
        return MovingLoads(
            t_s=self.t_s, x_m=self.x_m[:, None], force_down_n=self.contact_force_down_n[:, None]
        )


def solve_smd_crossing(
    beam: ModalBeam,
    smd: SpringMassDamperPedestrian,
    speed_m_s: float,
    t_s: ArrayLike,
    *,
    x0_m: float = 0.0,
    t_end_s: float | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-11,
) -> SmdCrossing:
    """Integrate the beam modes and a moving SMD pedestrian together (RK45).

    Equations (``φ = φ(x(t))``, ``x = x0 + v t``, ``w_c = φᵀY``)::

        M Ÿ + C Ẏ + K Y = −φ F,
        m_h z̈ = −k (z − w_c) − c (ż − ẇ_c),
        F = m g + F_walk(t) − k (z − w_c) − c (ż − ẇ_c),

    with ``ẇ_c = φᵀẎ + v φ'ᵀY`` the rate of change of the deck displacement
    under the *moving* contact point, which is the rate of change of the
    damper's length. The beam and the SMD start at rest (the SMD at its static
    position), so a pedestrian placed on the span at ``t = 0`` arrives as a
    suddenly applied weight. After the last sample of ``t_s`` the pedestrian is
    gone and the beam vibrates freely until ``t_end_s``.

    Parameters
    ----------
    beam : ModalBeam
    smd : SpringMassDamperPedestrian
    speed_m_s : float
        Walking speed in m/s (0: standing at ``x0_m``).
    t_s : array_like, shape (N,)
        Output samples of the crossing in s, starting at 0.
    x0_m : float
        Position at ``t = 0`` in m.
    t_end_s : float, optional
        End time in s (default: the last sample).
    rtol, atol : float
        Tolerances of :func:`scipy.integrate.solve_ivp`.

    Returns
    -------
    SmdCrossing
    """
    t = _time_grid(t_s)
    v_walk = _speed(speed_m_s)
    x0 = float(x0_m)
    if not math.isfinite(x0):
        raise BridgeError(f"x0_m must be finite, got {x0_m!r}")
    t_end = float(t[-1]) if t_end_s is None else float(t_end_s)
    if not math.isfinite(t_end) or t_end < t[-1]:
        raise BridgeError(f"t_end_s must be >= the last sample {t[-1]} s, got {t_end_s!r}")
    n = beam.n_modes
    m_d, c_d, k_d = beam.modal_masses_kg, beam.modal_dampings_n_s_m, beam.modal_stiffnesses_n_m
    m_h, k_h, c_h = smd.smd_mass_kg, smd.stiffness_n_m, smd.damping_n_s_m
    weight = smd.mass_kg * smd.gravity_m_s2

    def contact(tt: FloatArray, y: FloatArray, ydot: FloatArray, z: FloatArray, zd: FloatArray):
        x = x0 + v_walk * tt
        phi = beam.mode_shapes(x)
        w = np.sum(phi * y, axis=-1)
        wdot = np.sum(phi * ydot, axis=-1) + v_walk * np.sum(beam.mode_slopes(x) * y, axis=-1)
        spring = k_h * (z - w) + c_h * (zd - wdot)
        force = weight + smd.walking_force_down_n(tt) - spring
        return x, phi, spring, force

    # The right-hand side is called ~10⁵ times: the same equations as ``contact``
    # for one scalar time, with the walking force's harmonics precomputed.
    wavenumbers = np.pi / beam.length_m * np.arange(1, n + 1)
    span = beam.length_m
    walk = smd.walking_force
    if walk is None:
        walk_amp = walk_omega = walk_phase = np.zeros(0)
    else:
        walk_amp = walk.weight_n * np.asarray(walk.dlfs)
        walk_omega = 2.0 * np.pi * walk.pacing_frequency_hz * np.arange(1, len(walk.dlfs) + 1)
        walk_phase = np.asarray(walk.phases_rad)
    out = np.empty(2 * n + 2)

    def rhs(tt: float, state: FloatArray) -> FloatArray:
        y, ydot, z, zd = state[:n], state[n : 2 * n], state[2 * n], state[2 * n + 1]
        x = x0 + v_walk * tt
        if 0.0 <= x <= span:
            arg = wavenumbers * x
            phi = np.sin(arg)
            w = phi @ y
            wdot = phi @ ydot + v_walk * ((wavenumbers * np.cos(arg)) @ y)
        else:
            phi = np.zeros(n)
            w = wdot = 0.0
        spring = k_h * (z - w) + c_h * (zd - wdot)
        force = weight + walk_amp @ np.sin(walk_omega * tt - walk_phase) - spring
        out[:n] = ydot
        out[n : 2 * n] = (-phi * force - c_d * ydot - k_d * y) / m_d
        out[2 * n] = zd
        out[2 * n + 1] = -spring / m_h
        return out.copy()

    sol = solve_ivp(
        rhs,
        (float(t[0]), float(t[-1])),
        np.zeros(2 * n + 2),
        method="RK45",
        t_eval=t,
        rtol=rtol,
        atol=atol,
        max_step=float(np.min(np.diff(t))),
    )
    if not sol.success:
        raise BridgeError(f"RK45 failed on the SMD crossing: {sol.message}")
    st = sol.y.T
    y, ydot, z, zd = st[:, :n], st[:, n : 2 * n], st[:, 2 * n], st[:, 2 * n + 1]
    x, phi, _, force = contact(t, y, ydot, z, zd)
    yddot = (-phi * force[:, None] - c_d * ydot - k_d * y) / m_d
    t_all, y_all, v_all, a_all = [t], [y], [ydot], [yddot]
    if t_end > t[-1]:
        dt = float(t[-1] - t[-2])
        n_free = max(1, math.ceil((t_end - t[-1]) / dt - 1e-9))
        t_free = t[-1] + (t_end - t[-1]) * np.arange(1, n_free + 1) / n_free

        def rhs_free(tt: float, state: FloatArray) -> FloatArray:
            yy, vv = state[:n], state[n:]
            return np.concatenate([vv, -(c_d * vv + k_d * yy) / m_d])

        free = solve_ivp(
            rhs_free,
            (float(t[-1]), float(t_free[-1])),
            st[-1, : 2 * n],
            method="RK45",
            t_eval=t_free,
            rtol=rtol,
            atol=atol,
            max_step=dt,
        )
        if not free.success:
            raise BridgeError(
                f"RK45 failed on the free vibration after the crossing: {free.message}"
            )
        yf, vf = free.y[:n].T, free.y[n:].T
        t_all.append(t_free)
        y_all.append(yf)
        v_all.append(vf)
        a_all.append(-(c_d * vf + k_d * yf) / m_d)
    response = BeamResponse(
        t_s=np.concatenate(t_all),
        y_m=np.vstack(y_all),
        ydot_m_s=np.vstack(v_all),
        yddot_m_s2=np.vstack(a_all),
        beam=beam,
        method="rk45-smd",
    )
    return SmdCrossing(
        response=response,
        t_s=t,
        x_m=x,
        body_displacement_m=z,
        body_velocity_m_s=zd,
        contact_force_down_n=force,
    )
