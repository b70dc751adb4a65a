"""Modal model of a simply supported beam under moving loads.

The module knows nothing about walkers: it takes load histories on a time grid
(:class:`MovingLoads`) and integrates the modal equations of the beam (paper
section 2.2–2.3, eqs 5–21).

Conventions
-----------
* ``x`` runs along the span from the left support (0 ≤ x ≤ L), ``z`` points up.
* Deck displacement, velocity and acceleration are positive **upward**.
* Loads are given as ``force_down_n``: the vertical force a load exerts on the
  deck, positive **downward**. For a pedestrian this is the vertical ground
  reaction on the foot. A static load ``P`` at midspan therefore gives
  ``w(L/2) = -P L³ / (48 E I)``.
* Mode ``n`` (1-based) has the shape ``φ_n(x) = sin(nπx/L)`` on the span and is
  zero off it, so a load point before the left or past the right support does
  not act on the beam.
* With modal coordinates ``Y`` (``w(x, t) = Σ_n φ_n(x) Y_n(t)``), the modal
  equations are (paper eq 18)::

      [M + m_p S(t) Sᵀ(t)] Ÿ + C Ẏ + K Y = P(t),
      P_n(t) = -Σ_k φ_n(x_k(t)) F_k(t),   S_n(t) = Σ_k s_k(t) φ_n(x_k(t)),

  where ``F_k`` is ``force_down_n`` of load point ``k``, ``m_p`` an optional
  rigid body carried by the load points and ``s_k`` its share on point ``k``.
  The carried body has one vertical acceleration, the share-weighted deck
  acceleration under the load points ``a_g = Sᵀ Ÿ`` (paper eq 14).

Times are in s, lengths in m, masses in kg, forces in N (SI throughout).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from hsi_pin.errors import BridgeError

from ._checks import positive_finite

__all__ = [
    "BeamResponse",
    "EnergyBalance",
    "LoadPointResponse",
    "ModalBeam",
    "MovingLoads",
    "concrete_youngs_modulus_pa",
    "energy_balance",
    "solve",
    "solve_newmark",
    "solve_rk45",
]

FloatArray = NDArray[np.float64]


# ---------------------------------------------------------------------------
# validation helpers
# ---------------------------------------------------------------------------


def _damping(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v) or not 0.0 <= v < 1.0:
        raise BridgeError(f"{name} must lie in [0, 1), got {value!r}")
    return v


def concrete_youngs_modulus_pa(compressive_strength_pa: float) -> float:
    """Young's modulus of normal-weight concrete after ACI 318.

    ``E_c = 4700 √f'c`` with both in MPa (ACI 318, normal-weight concrete), the
    relation the paper uses for its Table 1 beam.

    Parameters
    ----------
    compressive_strength_pa : float
        Specified compressive strength f'c in Pa (28 MPa is ``28e6``).

    Returns
    -------
    float
        Young's modulus in Pa.
    """
    fc_pa = positive_finite("compressive_strength_pa", compressive_strength_pa, BridgeError)
    return 4700.0 * math.sqrt(fc_pa / 1e6) * 1e6


# ---------------------------------------------------------------------------
# the beam
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ModalBeam:
    """Simply supported prismatic beam described by its first modes.

    Mode ``n`` (1-based, ``n = 1 .. len(frequencies_hz)``) has the shape
    ``sin(nπx/L)``, the natural frequency ``frequencies_hz[n-1]`` and the modal
    damping ratio ``damping_ratios[n-1]``.

    Parameters
    ----------
    length_m : float
        Span L in m.
    mass_per_length_kg_m : float
        Mass per unit length m̄ in kg/m.
    frequencies_hz : tuple of float
        Natural frequencies in Hz, one per mode.
    damping_ratios : tuple of float
        Modal damping ratios, one per mode, each in [0, 1).
    flexural_rigidity_n_m2 : float or None
        EI in N m², when known (``None`` for a beam built from frequencies).
    """

    length_m: float
    mass_per_length_kg_m: float
    frequencies_hz: tuple[float, ...]
    damping_ratios: tuple[float, ...]
    flexural_rigidity_n_m2: float | None = None

    def __post_init__(self) -> None:
        positive_finite("length_m", self.length_m, BridgeError)
        positive_finite("mass_per_length_kg_m", self.mass_per_length_kg_m, BridgeError)
        freqs = tuple(float(f) for f in np.atleast_1d(self.frequencies_hz))
        ratios = tuple(float(z) for z in np.atleast_1d(self.damping_ratios))
        if len(freqs) == 0:
            raise BridgeError("frequencies_hz must list at least one mode, got none")
        for i, f in enumerate(freqs):
            positive_finite(f"frequencies_hz[{i}]", f, BridgeError)
        if len(ratios) != len(freqs):
            raise BridgeError(
                f"damping_ratios must have one entry per mode ({len(freqs)}), got {len(ratios)}"
            )
        for i, z in enumerate(ratios):
            _damping(f"damping_ratios[{i}]", z)
        if self.flexural_rigidity_n_m2 is not None:
            positive_finite("flexural_rigidity_n_m2", self.flexural_rigidity_n_m2, BridgeError)
        # frozen: normalise containers so that equality and hashing behave
        object.__setattr__(self, "frequencies_hz", freqs)
        object.__setattr__(self, "damping_ratios", ratios)

    # -- constructors -------------------------------------------------------

    @classmethod
    def from_geometry(
        cls,
        *,
        length_m: float,
        youngs_modulus_pa: float,
        density_kg_m3: float,
        width_m: float,
        depth_m: float,
        second_moment_m4: float | None = None,
        n_modes: int = 3,
        damping_ratio: float = 0.05,
    ) -> ModalBeam:
        """Beam of rectangular section from its material and geometry.

        ``f_n = (nπ)²/(2π) √(EI/(m̄L⁴))`` (paper eq 5) with ``m̄ = ρ b h`` and,
        unless ``second_moment_m4`` is given, ``I = b h³/12``.

        Parameters
        ----------
        length_m : float
            Span in m.
        youngs_modulus_pa : float
            Young's modulus E in Pa.
        density_kg_m3 : float
            Density ρ in kg/m³.
        width_m, depth_m : float
            Section width b and depth h in m (they give m̄, and I by default).
        second_moment_m4 : float, optional
            Second moment of area in m⁴, overriding ``b h³/12``.
        n_modes : int
            Number of modes kept.
        damping_ratio : float
            Damping ratio applied to every mode.
        """
        length = positive_finite("length_m", length_m, BridgeError)
        e = positive_finite("youngs_modulus_pa", youngs_modulus_pa, BridgeError)
        rho = positive_finite("density_kg_m3", density_kg_m3, BridgeError)
        b = positive_finite("width_m", width_m, BridgeError)
        h = positive_finite("depth_m", depth_m, BridgeError)
        i_m4 = (
            b * h**3 / 12.0
            if second_moment_m4 is None
            else positive_finite("second_moment_m4", second_moment_m4, BridgeError)
        )
        if isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 1:
            raise BridgeError(f"n_modes must be an integer >= 1, got {n_modes!r}")
        zeta = _damping("damping_ratio", damping_ratio)
        mbar = rho * b * h
        ei = e * i_m4
        n = np.arange(1, int(n_modes) + 1)
        freqs = (n * np.pi) ** 2 / (2.0 * np.pi) * np.sqrt(ei / (mbar * length**4))
        return cls(
            length_m=length,
            mass_per_length_kg_m=mbar,
            frequencies_hz=tuple(freqs.tolist()),
            damping_ratios=(zeta,) * int(n_modes),
            flexural_rigidity_n_m2=ei,
        )

    @classmethod
    def from_frequencies(
        cls,
        *,
        length_m: float,
        frequencies_hz: ArrayLike,
        mass_per_length_kg_m: float,
        damping_ratios: ArrayLike | float,
    ) -> ModalBeam:
        """Beam from given modal frequencies and mass per length.

        The paper's reproduction case needs this: its Table 1 frequencies are
        used as Hz with ``m̄ = 2300 · 2 · 0.031 = 142.6`` kg/m, which no
        consistent E I gives (see the reference NOTES).

        Parameters
        ----------
        length_m : float
            Span in m.
        frequencies_hz : array_like
            Natural frequencies in Hz, one per mode.
        mass_per_length_kg_m : float
            Mass per unit length in kg/m.
        damping_ratios : array_like or float
            One ratio per mode, or one value for all modes.
        """
        freqs = tuple(float(f) for f in np.atleast_1d(np.asarray(frequencies_hz, float)))
        ratios_arr = np.atleast_1d(np.asarray(damping_ratios, float))
        if ratios_arr.size == 1:
            ratios_arr = np.full(len(freqs), ratios_arr[0])
        return cls(
            length_m=length_m,
            mass_per_length_kg_m=mass_per_length_kg_m,
            frequencies_hz=freqs,
            damping_ratios=tuple(ratios_arr.tolist()),
        )

    # -- modal properties ---------------------------------------------------

    @property
    def n_modes(self) -> int:
        """Number of modes kept."""
        return len(self.frequencies_hz)

    @property
    def omega_rad_s(self) -> FloatArray:
        """Circular natural frequencies ω_n = 2π f_n in rad/s, shape (n_modes,)."""
        return 2.0 * np.pi * np.asarray(self.frequencies_hz)

    @property
    def modal_masses_kg(self) -> FloatArray:
        """Modal masses ``M_n = ∫ φ_n² m̄ dx = m̄ L / 2`` in kg (paper eq 10)."""
        return np.full(self.n_modes, 0.5 * self.mass_per_length_kg_m * self.length_m)

    @property
    def modal_stiffnesses_n_m(self) -> FloatArray:
        """Modal stiffnesses ``K_n = ω_n² M_n`` in N/m (paper eq 21)."""
        return self.omega_rad_s**2 * self.modal_masses_kg

    @property
    def modal_dampings_n_s_m(self) -> FloatArray:
        """Modal damping coefficients ``C_n = 2 ζ_n ω_n M_n`` in N s/m (paper eq 20)."""
        return 2.0 * np.asarray(self.damping_ratios) * self.omega_rad_s * self.modal_masses_kg

    def mode_shapes(self, x_m: ArrayLike) -> FloatArray:
        """Mode shapes ``sin(nπx/L)`` at positions ``x_m``.

        Parameters
        ----------
        x_m : array_like
            Positions in m, any shape.

        Returns
        -------
        ndarray
            Shape ``x_m.shape + (n_modes,)``; zero where ``x < 0`` or ``x > L``
            (a load off the span does not act on it).
        """
        x = np.asarray(x_m, dtype=float)
        n = np.arange(1, self.n_modes + 1)
        phi = np.sin(np.pi / self.length_m * x[..., None] * n)
        on_span = (x >= 0.0) & (x <= self.length_m)
        return np.where(on_span[..., None], phi, 0.0)

    def mode_slopes(self, x_m: ArrayLike) -> FloatArray:
        """Slopes ``dφ_n/dx = (nπ/L) cos(nπx/L)`` in 1/m, zero off the span."""
        x = np.asarray(x_m, dtype=float)
        k = np.pi / self.length_m * np.arange(1, self.n_modes + 1)
        slope = k * np.cos(x[..., None] * k)
        on_span = (x >= 0.0) & (x <= self.length_m)
        return np.where(on_span[..., None], slope, 0.0)


# ---------------------------------------------------------------------------
# load histories
# ---------------------------------------------------------------------------


def _as_grid_array(name: str, value: ArrayLike, n_t: int) -> FloatArray:
    # a private copy: the stored arrays are made read-only, the caller's must not be
    arr = np.array(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != n_t:
        raise BridgeError(
            f"{name} must have shape (N, K) with N = len(t_s) = {n_t}, got shape {np.shape(value)}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise BridgeError(f"{name} must be finite, got {arr[tuple(bad)]} at index {tuple(bad)}")
    return arr


@dataclass(frozen=True, eq=False)
class MovingLoads:
    """Vertical point loads moving over the deck, sampled on a common time grid.

    Between samples the positions, forces and shares are interpolated linearly
    in time; after the last sample the loads (and the carried mass) are gone.

    Parameters
    ----------
    t_s : array_like, shape (N,)
        Sample times in s, strictly increasing, N ≥ 2.
    x_m : array_like, shape (N, K)
        Positions of the K load points along the span in m (a 1-D array is one
        load point). Positions off the span are allowed: those loads do not act.
    force_down_n : array_like, shape (N, K)
        Force each load point exerts on the deck in N, positive downward. When a
        carried mass is given these must be the body's *rigid-ground* forces,
        i.e. exclude the body's inertial reaction to the deck motion, which the
        solvers add through ``carried_mass_kg`` (paper eq 15–18).
    carried_mass_kg : float
        Mass in kg of one rigid body that rides on the load points and follows
        the deck's share-weighted acceleration ``a_g`` (e.g. the pedestrian mass
        m_p); 0 for none.
    mass_shares : array_like, shape (N, K), optional
        Share of the carried body resting on each load point, each ≥ 0 and each
        row summing to ≤ 1 (the paper's ``1 - D(t)`` and ``D(t)``). Needed when
        ``carried_mass_kg > 0``; when given with no mass it only defines the
        contact acceleration reported by :meth:`BeamResponse.at_loads`.
    """

    t_s: FloatArray
    x_m: FloatArray
    force_down_n: FloatArray
    carried_mass_kg: float = 0.0
    mass_shares: FloatArray | None = None

    def __post_init__(self) -> None:
        t = np.array(self.t_s, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise BridgeError(
                f"t_s must be a 1-D array of at least 2 times, got shape {np.shape(self.t_s)}"
            )
        if not np.all(np.isfinite(t)):
            raise BridgeError("t_s must be finite")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0))
            raise BridgeError(
                f"t_s must be strictly increasing, but t_s[{i + 1}] = {t[i + 1]} "
                f"<= t_s[{i}] = {t[i]}"
            )
        x = _as_grid_array("x_m", self.x_m, t.size)
        f = _as_grid_array("force_down_n", self.force_down_n, t.size)
        if f.shape != x.shape:
            raise BridgeError(f"force_down_n must have the shape of x_m {x.shape}, got {f.shape}")
        m = float(self.carried_mass_kg)
        if not math.isfinite(m) or m < 0.0:
            raise BridgeError(
                f"carried_mass_kg must be finite and >= 0, got {self.carried_mass_kg!r}"
            )
        shares = None
        if self.mass_shares is not None:
            shares = _as_grid_array("mass_shares", self.mass_shares, t.size)
            if shares.shape != x.shape:
                raise BridgeError(
                    f"mass_shares must have the shape of x_m {x.shape}, got {shares.shape}"
                )
            if np.any(shares < 0.0):
                bad = np.argwhere(shares < 0.0)[0]
                raise BridgeError(
                    f"mass_shares must be >= 0, got {shares[tuple(bad)]} at index {tuple(bad)}"
                )
            row_sum = shares.sum(axis=1)
            # a round-off allowance so that shares built as s and 1 - s pass
            if np.any(row_sum > 1.0 + 1e-9):
                i = int(np.argmax(row_sum))
                raise BridgeError(
                    f"mass_shares rows must sum to <= 1, row {i} (t = {t[i]} s) sums to "
                    f"{row_sum[i]}"
                )
        elif m > 0.0:
            raise BridgeError(
                f"carried_mass_kg = {m} needs mass_shares (shape {x.shape}) to say "
                "which load points carry the body"
            )
        for name, value in (("t_s", t), ("x_m", x), ("force_down_n", f), ("mass_shares", shares)):
            if value is not None:
                value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "carried_mass_kg", m)

    @property
    def n_points(self) -> int:
        """Number K of load points."""
        return self.x_m.shape[1]

    def resampled(self, t_s: ArrayLike) -> MovingLoads:
        """The same loads linearly interpolated onto ``t_s`` (within the original span)."""
        t_new = np.asarray(t_s, dtype=float)
        if t_new.ndim != 1 or t_new[0] < self.t_s[0] or t_new[-1] > self.t_s[-1]:
            raise BridgeError(
                f"resampling times must lie in [{self.t_s[0]}, {self.t_s[-1]}] s, got "
                f"[{t_new.min()}, {t_new.max()}]"
            )
        idx, w = _bracket(self.t_s, t_new)

        def lerp(a: FloatArray) -> FloatArray:
            return a[idx] + w[:, None] * (a[idx + 1] - a[idx])

        return MovingLoads(
            t_s=t_new,
            x_m=lerp(self.x_m),
            force_down_n=lerp(self.force_down_n),
            carried_mass_kg=self.carried_mass_kg,
            mass_shares=None if self.mass_shares is None else lerp(self.mass_shares),
        )


def _bracket(t_grid: FloatArray, t: FloatArray) -> tuple[NDArray[np.intp], FloatArray]:
    """Left sample index and linear weight of each time in ``t`` on ``t_grid``."""
    idx = np.clip(np.searchsorted(t_grid, t, side="right") - 1, 0, t_grid.size - 2)
    w = (t - t_grid[idx]) / (t_grid[idx + 1] - t_grid[idx])
    return idx, w


def _modal_loads(beam: ModalBeam, loads: MovingLoads) -> tuple[FloatArray, FloatArray | None]:
    """Modal forces P (N, n) and carried-mass vectors S (N, n) at the samples."""
    phi = beam.mode_shapes(loads.x_m)  # (N, K, n)
    p = -np.einsum("tkn,tk->tn", phi, loads.force_down_n)
    s = None
    if loads.carried_mass_kg > 0.0:
        s = np.einsum("tkn,tk->tn", phi, loads.mass_shares)
    return p, s


# ---------------------------------------------------------------------------
# response
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class LoadPointResponse:
    """Deck motion under each load point, on the load history's time grid.

    Attributes
    ----------
    displacement_m, velocity_m_s, acceleration_m_s2 : ndarray, shape (N, K)
        Deck displacement, velocity ``Σ φ_n(x_k) Ẏ_n`` and acceleration
        ``Σ φ_n(x_k) Ÿ_n`` (upward positive) at the load points. These are the
        deck's local motion at the point currently under the load, not the total
        time derivative following the moving point.
    contact_acceleration_m_s2 : ndarray, shape (N,), or None
        Share-weighted deck acceleration ``a_g = Σ_k s_k ẅ(x_k)`` (paper eq 14),
        ``None`` when the load history has no mass shares.
    """

    displacement_m: FloatArray
    velocity_m_s: FloatArray
    acceleration_m_s2: FloatArray
    contact_acceleration_m_s2: FloatArray | None


@dataclass(frozen=True, eq=False)
class BeamResponse:
    """Modal response of a beam on a time grid.

    Attributes
    ----------
    t_s : ndarray, shape (N,)
        Times in s; the load samples followed by the free-vibration samples.
    y_m, ydot_m_s, yddot_m_s2 : ndarray, shape (N, n_modes)
        Modal displacement Y, velocity Ẏ and acceleration Ÿ (upward positive,
        with ``w = Σ φ_n Y_n``).
    beam : ModalBeam
        The beam solved.
    """

    t_s: FloatArray
    y_m: FloatArray
    ydot_m_s: FloatArray
    yddot_m_s2: FloatArray
    beam: ModalBeam
    method: str = field(default="")

    def _at(self, modal: FloatArray, x_m: ArrayLike) -> FloatArray:
        phi = self.beam.mode_shapes(x_m)  # x.shape + (n,)
        return np.einsum("tn,...n->t...", modal, phi)

    def displacement_m(self, x_m: ArrayLike) -> FloatArray:
        """Deck displacement in m (upward) at fixed positions; shape (N,) + shape of x."""
        return self._at(self.y_m, x_m)

    def velocity_m_s(self, x_m: ArrayLike) -> FloatArray:
        """Deck velocity in m/s (upward) at fixed positions; shape (N,) + shape of x."""
        return self._at(self.ydot_m_s, x_m)

    def acceleration_m_s2(self, x_m: ArrayLike) -> FloatArray:
        """Deck acceleration in m/s² (upward) at fixed positions; shape (N,) + shape of x."""
        return self._at(self.yddot_m_s2, x_m)

    def at_loads(self, loads: MovingLoads) -> LoadPointResponse:
        """Deck motion under each load point of ``loads`` at its samples.

        The response grid must start with the samples of ``loads`` (as the
        solvers return it); the free-vibration tail is not included.
        """
        n_t = loads.t_s.size
        if self.t_s.size < n_t or not np.allclose(self.t_s[:n_t], loads.t_s, rtol=0, atol=1e-9):
            raise BridgeError(
                "at_loads needs a response whose time grid starts with the load samples "
                f"({n_t} samples from {loads.t_s[0]} s to {loads.t_s[-1]} s)"
            )
        phi = self.beam.mode_shapes(loads.x_m)  # (N, K, n)
        disp = np.einsum("tkn,tn->tk", phi, self.y_m[:n_t])
        vel = np.einsum("tkn,tn->tk", phi, self.ydot_m_s[:n_t])
        acc = np.einsum("tkn,tn->tk", phi, self.yddot_m_s2[:n_t])
        a_g = None
        if loads.mass_shares is not None:
            a_g = np.sum(loads.mass_shares * acc, axis=1)
        return LoadPointResponse(disp, vel, acc, a_g)


# ---------------------------------------------------------------------------
# solvers
# ---------------------------------------------------------------------------


def _initial_state(
    beam: ModalBeam, y0_m: ArrayLike | None, ydot0_m_s: ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    out = []
    for name, value in (("y0_m", y0_m), ("ydot0_m_s", ydot0_m_s)):
        if value is None:
            out.append(np.zeros(beam.n_modes))
            continue
        arr = np.asarray(value, dtype=float)
        if arr.shape != (beam.n_modes,) or not np.all(np.isfinite(arr)):
            raise BridgeError(
                f"{name} must be {beam.n_modes} finite modal values, got {np.shape(value)}"
            )
        out.append(arr)
    return out[0], out[1]


def _end_time(loads: MovingLoads, t_end_s: float | None) -> float:
    if t_end_s is None:
        return float(loads.t_s[-1])
    t_end = float(t_end_s)
    if not math.isfinite(t_end) or t_end < loads.t_s[-1]:
        raise BridgeError(
            f"t_end_s must be >= the last load sample {loads.t_s[-1]} s, got {t_end_s!r}"
        )
    return t_end


def _free_grid(loads: MovingLoads, t_end: float) -> FloatArray:
    """Free-vibration times after the last sample, at about the last sample spacing."""
    t_last = float(loads.t_s[-1])
    if t_end <= t_last:
        return np.empty(0)
    dt = float(loads.t_s[-1] - loads.t_s[-2])
    n = max(1, math.ceil((t_end - t_last) / dt - 1e-9))
    return t_last + (t_end - t_last) * np.arange(1, n + 1) / n


def _solve_diag_rank1(
    diag: FloatArray, mass: float, s: FloatArray | None, rhs: FloatArray
) -> FloatArray:
    """Solve ``(diag + mass s sᵀ) a = rhs`` row by row (Sherman–Morrison).

    ``diag`` (n,), ``s`` and ``rhs`` (..., n). The matrix is diagonal plus a
    rank-one update, so this is exact and avoids a dense solve per sample.
    """
    a0 = rhs / diag
    if s is None or mass == 0.0:
        return a0
    q = s / diag
    coef = mass * np.sum(s * a0, axis=-1) / (1.0 + mass * np.sum(s * q, axis=-1))
    return a0 - coef[..., None] * q


def solve_rk45(
    beam: ModalBeam,
    loads: MovingLoads,
    t_end_s: float | None = None,
    *,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step_s: float | None = None,
    y0_m: ArrayLike | None = None,
    ydot0_m_s: ArrayLike | None = None,
) -> BeamResponse:
    """Integrate the modal equations with SciPy's RK45 (the paper's ode45).

    The loads are interpolated linearly in time between samples (positions,
    forces and shares, then the mode shapes are evaluated at the interpolated
    positions) and the time-varying mass matrix is solved at every right-hand
    side call. After the last sample the loads are zero and the beam vibrates
    freely until ``t_end_s``.

    Parameters
    ----------
    beam : ModalBeam
    loads : MovingLoads
    t_end_s : float, optional
        End time in s, ≥ the last load sample (default: the last sample).
    rtol, atol : float
        Tolerances passed to :func:`scipy.integrate.solve_ivp` (``atol`` applies
        to modal displacements in m and velocities in m/s alike).
    max_step_s : float, optional
        Largest step in s; by default the smallest sample spacing, so that no
        load sample is stepped over.
    y0_m, ydot0_m_s : array_like, optional
        Initial modal displacement and velocity (default: at rest).

    Returns
    -------
    BeamResponse
        On the load samples followed by the free-vibration grid of
        :func:`solve_newmark`.
    """
    t_end = _end_time(loads, t_end_s)
    y0, v0 = _initial_state(beam, y0_m, ydot0_m_s)
    n = beam.n_modes
    m_diag = beam.modal_masses_kg
    c_diag = beam.modal_dampings_n_s_m
    k_diag = beam.modal_stiffnesses_n_m
    t_grid = loads.t_s
    mass = loads.carried_mass_kg
    shares = loads.mass_shares
    if max_step_s is None:
        max_step = float(np.min(np.diff(t_grid)))
    else:
        max_step = positive_finite("max_step_s", max_step_s, BridgeError)

    def forcing(t: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        idx, w = _bracket(t_grid, t)
        x = loads.x_m[idx] + w[:, None] * (loads.x_m[idx + 1] - loads.x_m[idx])
        f = loads.force_down_n[idx] + w[:, None] * (
            loads.force_down_n[idx + 1] - loads.force_down_n[idx]
        )
        phi = beam.mode_shapes(x)
        p = -np.einsum("tkn,tk->tn", phi, f)
        s = None
        if mass > 0.0:
            sh = shares[idx] + w[:, None] * (shares[idx + 1] - shares[idx])
            s = np.einsum("tkn,tk->tn", phi, sh)
        return p, s

    # The right-hand side is called ~10⁴–10⁵ times: keep it to a few small NumPy
    # operations on precomputed per-interval slopes (the same interpolation as
    # ``forcing`` above, written for one scalar time).
    inv_dt = 1.0 / np.diff(t_grid)
    x_lo, dx = loads.x_m[:-1], np.diff(loads.x_m, axis=0)
    f_lo, df = loads.force_down_n[:-1], np.diff(loads.force_down_n, axis=0)
    if mass > 0.0:
        s_lo, ds = shares[:-1], np.diff(shares, axis=0)
    wavenumbers = np.pi / beam.length_m * np.arange(1, n + 1)
    span = beam.length_m
    last = t_grid.size - 2

    def rhs_loaded(t: float, state: FloatArray) -> FloatArray:
        y, v = state[:n], state[n:]
        j = min(max(int(np.searchsorted(t_grid, t, side="right")) - 1, 0), last)
        w = (t - t_grid[j]) * inv_dt[j]
        x = x_lo[j] + w * dx[j]
        phi = np.sin(np.multiply.outer(x, wavenumbers))
        phi *= ((x >= 0.0) & (x <= span))[:, None]
        rhs = -((f_lo[j] + w * df[j]) @ phi) - c_diag * v - k_diag * y
        acc = rhs / m_diag
        if mass > 0.0:
            s = (s_lo[j] + w * ds[j]) @ phi
            q = s / m_diag
            acc -= (mass * (s @ acc) / (1.0 + mass * (s @ q))) * q
        return np.concatenate([v, acc])

    def rhs_free(t: float, state: FloatArray) -> FloatArray:
        y, v = state[:n], state[n:]
        return np.concatenate([v, -(c_diag * v + k_diag * y) / m_diag])

    sol = solve_ivp(
        rhs_loaded,
        (float(t_grid[0]), float(t_grid[-1])),
        np.concatenate([y0, v0]),
        method="RK45",
        t_eval=t_grid,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
    )
    if not sol.success:
        raise BridgeError(f"RK45 failed on the loaded phase: {sol.message}")
    states = sol.y.T
    p, s = forcing(t_grid)
    acc = _solve_diag_rank1(m_diag, mass, s, p - c_diag * states[:, n:] - k_diag * states[:, :n])
    t_out, accs = [t_grid], [acc]
    t_free = _free_grid(loads, t_end)
    if t_free.size:
        sol_free = solve_ivp(
            rhs_free,
            (float(t_grid[-1]), float(t_free[-1])),
            states[-1],
            method="RK45",
            t_eval=t_free,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
        if not sol_free.success:
            raise BridgeError(f"RK45 failed on the free-vibration phase: {sol_free.message}")
        free = sol_free.y.T
        states = np.vstack([states, free])
        accs.append(-(c_diag * free[:, n:] + k_diag * free[:, :n]) / m_diag)
        t_out.append(t_free)
    return BeamResponse(
        t_s=np.concatenate(t_out),
        y_m=states[:, :n],
        ydot_m_s=states[:, n:],
        yddot_m_s2=np.vstack(accs),
        beam=beam,
        method="rk45",
    )


def _newmark_march(
    t: FloatArray,
    m_diag: FloatArray,
    c_diag: FloatArray,
    k_diag: FloatArray,
    p: FloatArray,
    mass: float,
    s: FloatArray | None,
    y0: FloatArray,
    v0: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Average-acceleration Newmark (β = 1/4, γ = 1/2) with a time-varying mass.

    Every step is a linear map of the state ``x = (Y, Ẏ, Ÿ)``::

        x_{j+1} = T_j x_j + g_j,

    whose matrices depend only on the step size and the mass matrix at
    ``t_{j+1}``. They are built for all steps at once, so that the sequential
    part is one small matrix–vector product per step.
    """
    n = m_diag.size
    n_t = t.size
    dt = np.diff(t)  # (N-1,)
    eye = np.eye(n)
    # effective matrix at t_{j+1}: M(t_{j+1}) + dt/2 C + dt²/4 K (diag + rank 1)
    diag_eff = m_diag + 0.5 * dt[:, None] * c_diag + 0.25 * dt[:, None] ** 2 * k_diag
    a_eff = diag_eff[:, :, None] * eye  # (N-1, n, n)
    if s is not None and mass > 0.0:
        s1 = s[1:]
        a_eff = a_eff + mass * s1[:, :, None] * s1[:, None, :]
    g_inv = np.linalg.inv(a_eff)  # (N-1, n, n)
    # residual force r = P_{j+1} - B_j x_j with B_j = [K, C + dt K, dt/2 C + dt²/4 K]
    b_mat = np.concatenate(
        [
            np.broadcast_to(np.diag(k_diag), (n_t - 1, n, n)),
            np.diag(c_diag) + dt[:, None, None] * np.diag(k_diag),
            0.5 * dt[:, None, None] * np.diag(c_diag)
            + 0.25 * dt[:, None, None] ** 2 * np.diag(k_diag),
        ],
        axis=2,
    )  # (N-1, n, 3n)
    # kinematic part: Y+ = Y + dt Ẏ + dt²/4 (Ÿ + Ÿ+), Ẏ+ = Ẏ + dt/2 (Ÿ + Ÿ+)
    zero = np.zeros((n_t - 1, n, n))
    eye_t = np.broadcast_to(eye, (n_t - 1, n, n))
    e_mat = np.concatenate(
        [
            np.concatenate(
                [eye_t, dt[:, None, None] * eye, 0.25 * dt[:, None, None] ** 2 * eye], axis=2
            ),
            np.concatenate([zero, eye_t, 0.5 * dt[:, None, None] * eye], axis=2),
            np.concatenate([zero, zero, zero], axis=2),
        ],
        axis=1,
    )  # (N-1, 3n, 3n)
    f_mat = np.concatenate(
        [0.25 * dt[:, None, None] ** 2 * eye_t, 0.5 * dt[:, None, None] * eye_t, eye_t], axis=1
    )  # (N-1, 3n, n)
    fg = f_mat @ g_inv  # (N-1, 3n, n)
    t_mat = e_mat - fg @ b_mat
    g_vec = np.einsum("tij,tj->ti", fg, p[1:])

    s0 = None if s is None else s[0]
    a0 = _solve_diag_rank1(m_diag, mass, s0, p[0] - c_diag * v0 - k_diag * y0)
    states = np.empty((n_t, 3 * n))
    state = np.concatenate([y0, v0, a0])
    states[0] = state
    # the recursion is inherently sequential; the matrices are precomputed
    for j in range(n_t - 1):
        state = t_mat[j] @ state + g_vec[j]
        states[j + 1] = state
    return states[:, :n], states[:, n : 2 * n], states[:, 2 * n :]


def solve_newmark(
    beam: ModalBeam,
    loads: MovingLoads,
    t_end_s: float | None = None,
    *,
    substeps: int = 1,
    y0_m: ArrayLike | None = None,
    ydot0_m_s: ArrayLike | None = None,
) -> BeamResponse:
    """Integrate the modal equations with average-acceleration Newmark.

    The constant-average-acceleration scheme (β = 1/4, γ = 1/2) is applied to
    ``[M + m_p S Sᵀ] Ÿ + C Ẏ + K Y = P`` with the mass matrix taken at the end
    of each step. It is unconditionally stable and has no numerical damping;
    its period error is about ``(ω Δt)²/12``. After the last load sample the
    loads and the carried mass are gone: the acceleration is re-evaluated
    there without them (the load jumps to zero, the state is continuous) and
    the beam vibrates freely until ``t_end_s``.

    Parameters
    ----------
    beam : ModalBeam
    loads : MovingLoads
    t_end_s : float, optional
        End time in s, ≥ the last load sample (default: the last sample).
    substeps : int
        Newmark steps per load sample interval; the loads are interpolated
        linearly onto the finer grid. The response is returned on the load grid.
    y0_m, ydot0_m_s : array_like, optional
        Initial modal displacement and velocity (default: at rest).

    Returns
    -------
    BeamResponse
        On the load samples followed by the free-vibration samples (at about the
        last sample spacing).
    """
    if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
        raise BridgeError(f"substeps must be an integer >= 1, got {substeps!r}")
    substeps = int(substeps)
    t_end = _end_time(loads, t_end_s)
    y0, v0 = _initial_state(beam, y0_m, ydot0_m_s)
    m_diag = beam.modal_masses_kg
    c_diag = beam.modal_dampings_n_s_m
    k_diag = beam.modal_stiffnesses_n_m

    fine = loads
    if substeps > 1:
        frac = np.arange(substeps) / substeps
        t0, dts = loads.t_s[:-1], np.diff(loads.t_s)
        t_fine = np.append((t0[:, None] + dts[:, None] * frac).ravel(), loads.t_s[-1])
        fine = loads.resampled(t_fine)
    p, s = _modal_loads(beam, fine)
    y, v, a = _newmark_march(fine.t_s, m_diag, c_diag, k_diag, p, fine.carried_mass_kg, s, y0, v0)
    y, v, a = y[::substeps], v[::substeps], a[::substeps]
    t_out = [loads.t_s]
    t_free = _free_grid(loads, t_end)
    if t_free.size:
        t_f = np.concatenate([[loads.t_s[-1]], t_free])
        if substeps > 1:
            frac = np.arange(substeps) / substeps
            t_f_fine = np.append((t_f[:-1, None] + np.diff(t_f)[:, None] * frac).ravel(), t_f[-1])
        else:
            t_f_fine = t_f
        yf, vf, af = _newmark_march(
            t_f_fine,
            m_diag,
            c_diag,
            k_diag,
            np.zeros((t_f_fine.size, beam.n_modes)),
            0.0,
            None,
            y[-1],
            v[-1],
        )
        y = np.vstack([y, yf[substeps::substeps]])
        v = np.vstack([v, vf[substeps::substeps]])
        a = np.vstack([a, af[substeps::substeps]])
        t_out.append(t_free)
    return BeamResponse(
        t_s=np.concatenate(t_out), y_m=y, ydot_m_s=v, yddot_m_s2=a, beam=beam, method="newmark"
    )


def solve(
    beam: ModalBeam,
    loads: MovingLoads,
    t_end_s: float | None = None,
    *,
    method: str = "newmark",
    **options: object,
) -> BeamResponse:
    """Solve with ``method = "newmark"`` (:func:`solve_newmark`) or ``"rk45"``
    (:func:`solve_rk45`); ``options`` go to the chosen solver."""
    if method == "newmark":
        return solve_newmark(beam, loads, t_end_s, **options)  # type: ignore[arg-type]
    if method == "rk45":
        return solve_rk45(beam, loads, t_end_s, **options)  # type: ignore[arg-type]
    raise BridgeError(f"method must be 'newmark' or 'rk45', got {method!r}")


# ---------------------------------------------------------------------------
# energy diagnostic
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class EnergyBalance:
    """Energy bookkeeping of a beam response, all in J.

    Attributes
    ----------
    work_loads_j : float
        Work of the given forces on the deck, ``∫ Ẏᵀ P dt``.
    work_carried_mass_j : float
        Work of the carried body's inertial reaction on the deck,
        ``-∫ m_p (Sᵀ Ẏ)(Sᵀ Ÿ) dt`` (0 without a carried mass).
    modal_energy_change_j : float
        Change of ``½ ẎᵀMẎ + ½ YᵀKY`` from the first to the last sample.
    damping_dissipation_j : float
        ``∫ ẎᵀCẎ dt`` (≥ 0).
    """

    work_loads_j: float
    work_carried_mass_j: float
    modal_energy_change_j: float
    damping_dissipation_j: float

    @property
    def residual_j(self) -> float:
        """Work in minus energy stored and dissipated; ≈ 0 for an accurate solve."""
        return (
            self.work_loads_j
            + self.work_carried_mass_j
            - self.modal_energy_change_j
            - self.damping_dissipation_j
        )


def energy_balance(beam: ModalBeam, loads: MovingLoads, response: BeamResponse) -> EnergyBalance:
    """Energy balance of ``response`` under ``loads`` over the whole response.

    Time integrals use the trapezoidal rule on the response grid (loads zero
    after their last sample), so the residual measures both the integrator's
    and the quadrature's error, O(Δt²).
    """
    t = response.t_s
    n_t = loads.t_s.size
    if t.size < n_t or not np.allclose(t[:n_t], loads.t_s, rtol=0, atol=1e-9):
        raise BridgeError("energy_balance needs a response computed on the grid of these loads")
    p_l, s_l = _modal_loads(beam, loads)
    p = np.zeros_like(response.y_m)
    p[:n_t] = p_l
    v, y, a = response.ydot_m_s, response.y_m, response.yddot_m_s2
    m_diag = beam.modal_masses_kg
    power_loads = np.sum(v * p, axis=1)
    power_damping = np.sum(beam.modal_dampings_n_s_m * v**2, axis=1)
    power_mass = np.zeros(t.size)
    if s_l is not None:
        power_mass[:n_t] = (
            -loads.carried_mass_kg * np.sum(s_l * v[:n_t], axis=1) * np.sum(s_l * a[:n_t], axis=1)
        )
    energy = 0.5 * np.sum(m_diag * v**2 + beam.modal_stiffnesses_n_m * y**2, axis=1)

    # the loads stop at their last sample: integrate the loaded and free phases
    # separately so that the jump at t_N is not smeared over the next interval;
    # in the free phase only the damping power is nonzero, continuous at t_N
    def integral(power: FloatArray, free_start: float) -> float:
        total = np.trapezoid(power[:n_t], t[:n_t])
        if t.size > n_t:
            tail = power[n_t - 1 :].copy()
            tail[0] = free_start
            total += np.trapezoid(tail, t[n_t - 1 :])
        return float(total)

    return EnergyBalance(
        work_loads_j=integral(power_loads, 0.0),
        work_carried_mass_j=integral(power_mass, 0.0),
        modal_energy_change_j=float(energy[-1] - energy[0]),
        damping_dissipation_j=integral(power_damping, float(power_damping[n_t - 1])),
    )
