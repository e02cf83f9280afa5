"""Independent reference solutions for vehicle-bridge interaction (NumPy/SciPy only).

Nothing here imports or shares code with tivbi: these are the yardsticks that
tivbi's own VBI solvers are tested against (issue 5, "Must show";
``docs/references.md``, "Moving loads on a simply supported
Euler-Bernoulli beam").

Sign conventions (both references)
----------------------------------
* ``x`` runs along the beam from the left support (``x = 0``) to the right support
  (``x = L``); vehicles and forces travel towards ``+x`` at constant speed ``v``.
* Every vertical displacement is DOWNWARD POSITIVE: beam deflection ``w(x, t)``,
  body heave ``z_b``, wheelset heaves ``z_w``.  A downward force makes a positive
  deflection.
* Body pitch ``theta`` is positive NOSE-DOWN: the body point above the front axle
  moves down by ``z_b + a_f theta``, the one above the rear axle by
  ``z_b - a_r theta`` (``a_f``, ``a_r``: horizontal distances of the axles from the
  centre of mass).
* The road profile ``r(x)`` is the road ELEVATION (upward positive, metres).  The
  contact point under a wheel therefore moves down by ``u = w(x_i, t) - r(x_i)``
  with velocity ``du/dt = dw/dt + v dw/dx - v r'(x_i)`` (convective term included);
  off the span the road is rigid (``w = 0``).
* Spring and tyre forces are COMPRESSIVE POSITIVE.  Vehicle DOFs are measured from
  the static equilibrium on a flat rigid road, so the total force in a spring is
  its static preload plus the dynamic increment; contact forces are reported as
  totals (static wheel load included).

Beam model: simply supported Euler-Bernoulli beam, modes ``sin(n pi x / L)``,
``omega_n = (n pi / L)^2 sqrt(EI / m)``, modal mass ``m L / 2``, no damping.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

# ---------------------------------------------------------------------------
# Simply supported beam helpers
# ---------------------------------------------------------------------------


def beam_circular_frequencies_rps(L_m, EI_nm2, m_kgpm, n_modes):
    """``omega_n = (n pi / L)^2 sqrt(EI / m)`` for n = 1..n_modes (rad/s)."""
    n = np.arange(1, n_modes + 1)
    return (n * np.pi / L_m) ** 2 * np.sqrt(EI_nm2 / m_kgpm)


def first_frequency_hz(L_m, EI_nm2, m_kgpm):
    """``f_1 = (pi / (2 L^2)) sqrt(EI / m)``."""
    return np.pi / (2.0 * L_m**2) * np.sqrt(EI_nm2 / m_kgpm)


def speed_parameter_alpha(v_mps, L_m, EI_nm2, m_kgpm):
    """Frýba's speed parameter ``alpha = v / (2 f_1 L) = Omega_1 / omega_1``."""
    return v_mps / (2.0 * first_frequency_hz(L_m, EI_nm2, m_kgpm) * L_m)


def static_midspan_deflection_m(P_n, L_m, EI_nm2):
    """Static mid-span deflection under a force ``P`` at mid-span: ``P L^3 / (48 EI)``."""
    return P_n * L_m**3 / (48.0 * EI_nm2)


def static_midspan_influence_m(x_load_m, L_m, EI_nm2):
    """Exact static mid-span deflection per newton of a downward force at ``x_load_m``.

    ``a (3 L^2 - 4 a^2) / (48 EI)`` with ``a = min(x, L - x)``; zero off the span.
    """
    x = np.asarray(x_load_m, dtype=float)
    a = np.minimum(x, L_m - x)
    on = (x >= 0.0) & (x <= L_m)
    return np.where(on, a * (3.0 * L_m**2 - 4.0 * a**2) / (48.0 * EI_nm2), 0.0)


# ---------------------------------------------------------------------------
# 1. Constant moving force (Frýba 1972), closed-form modal series
# ---------------------------------------------------------------------------

# |omega_n - Omega_n| / omega_n below which mode n is treated as exactly resonant
_RESONANCE_RTOL = 1e-7


def _fryba_forced_state(a, omega, Omega, t):
    """Modal displacement and velocity of ``q'' + omega^2 q = a sin(Omega t)``,
    ``q(0) = q'(0) = 0``.  ``t`` has shape (nt, 1); the mode arrays shape (n_modes,)."""
    resonant = np.abs(omega - Omega) <= _RESONANCE_RTOL * omega
    denom = np.where(resonant, 1.0, omega**2 - Omega**2)
    q = a / denom * (np.sin(Omega * t) - Omega / omega * np.sin(omega * t))
    qd = a / denom * Omega * (np.cos(Omega * t) - np.cos(omega * t))
    # exact resonance: q = a / (2 omega^2) (sin(omega t) - omega t cos(omega t))
    q_res = a / (2.0 * omega**2) * (np.sin(omega * t) - omega * t * np.cos(omega * t))
    qd_res = 0.5 * a * t * np.sin(omega * t)
    return np.where(resonant, q_res, q), np.where(resonant, qd_res, qd)


def fryba_modal_coordinates_m(P_n, v_mps, L_m, EI_nm2, m_kgpm, t_s, n_modes=50):
    """Modal coordinates ``q_n(t)`` (shape (nt, n_modes)) of a constant force ``P``
    crossing the undamped beam from ``x = 0`` at ``t = 0`` (zero for ``t < 0``).

    While the force is on the span (``0 <= t <= T = L / v``)
    ``q_n = 2P / (m L (omega_n^2 - Omega_n^2)) (sin(Omega_n t) - (Omega_n/omega_n) sin(omega_n t))``,
    ``Omega_n = n pi v / L`` (limit form at exact resonance); after it leaves, each
    mode vibrates freely from its state at ``T``:
    ``q_n(t) = q_n(T) cos(omega_n (t - T)) + q_n'(T) / omega_n sin(omega_n (t - T))``.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))[:, None]
    n = np.arange(1, n_modes + 1)
    omega = beam_circular_frequencies_rps(L_m, EI_nm2, m_kgpm, n_modes)
    Omega = n * np.pi * v_mps / L_m
    a = 2.0 * P_n / (m_kgpm * L_m)
    T = L_m / v_mps
    q_on, _ = _fryba_forced_state(a, omega, Omega, np.minimum(t, T))
    qT, qdT = _fryba_forced_state(a, omega, Omega, np.array([[T]]))
    tau = np.maximum(t - T, 0.0)
    q_off = qT * np.cos(omega * tau) + qdT / omega * np.sin(omega * tau)
    return np.where(t < 0.0, 0.0, np.where(t <= T, q_on, q_off))


def fryba_moving_force(P_n, v_mps, L_m, EI_nm2, m_kgpm, x_m, t_s, n_modes=50):
    """Deflection ``w(x, t)`` (m, downward positive for a downward force ``P_n``) of
    the undamped simply supported beam under a constant force entering at ``x = 0``
    at ``t = 0`` with speed ``v_mps``: the modal series of
    :func:`fryba_modal_coordinates_m` (forced while on the span, exact free
    vibration after).  ``x_m`` and ``t_s`` broadcast against each other."""
    x = np.asarray(x_m, dtype=float)
    t = np.asarray(t_s, dtype=float)
    xb, tb = np.broadcast_arrays(x, t)
    q = fryba_modal_coordinates_m(P_n, v_mps, L_m, EI_nm2, m_kgpm, tb.ravel(), n_modes)
    n = np.arange(1, n_modes + 1)
    shapes = np.sin(np.outer(xb.ravel(), n) * np.pi / L_m)
    return np.sum(q * shapes, axis=1).reshape(xb.shape)


def fryba_peak_midspan(P_n, v_mps, L_m, EI_nm2, m_kgpm, n_modes=50, free_vibration_periods=2.0, n_samples=20001):
    """Peak mid-span deflection (m) and its time (s) for the moving constant force.

    The search covers the crossing ``[0, L/v]`` and ``free_vibration_periods``
    first-mode periods of free vibration after the force leaves; the best of
    ``n_samples`` samples per phase is refined with a bounded Brent search over the
    neighbouring sample interval.  Returns ``(peak_m, t_peak_s)``.
    """
    T = L_m / v_mps
    T1 = 1.0 / first_frequency_hz(L_m, EI_nm2, m_kgpm)

    def midspan(t):
        return fryba_moving_force(P_n, v_mps, L_m, EI_nm2, m_kgpm, 0.5 * L_m, t, n_modes)

    best = (-np.inf, 0.0)
    for t0, t1 in ((0.0, T), (T, T + free_vibration_periods * T1)):
        t = np.linspace(t0, t1, n_samples)
        w = midspan(t)
        k = int(np.argmax(w))
        lo, hi = t[max(k - 1, 0)], t[min(k + 1, n_samples - 1)]
        res = minimize_scalar(
            lambda s: -float(midspan(s)), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * (t1 - t0)}
        )
        cand = max((float(w[k]), float(t[k])), (-float(res.fun), float(res.x)))
        best = max(best, cand)
    return best


def fryba_dynamic_amplification(alpha, n_modes=50):
    """Peak mid-span deflection over ``P L^3 / (48 EI)`` for the speed parameter
    ``alpha`` (the ratio depends on nothing else; evaluated on a unit beam)."""
    L, EI, m = 1.0, 1.0, 1.0
    v = alpha * 2.0 * first_frequency_hz(L, EI, m) * L
    peak, _ = fryba_peak_midspan(1.0, v, L, EI, m, n_modes)
    return peak / static_midspan_deflection_m(1.0, L, EI)


# ---------------------------------------------------------------------------
# 2. Half car (4 DOF) on the simply supported beam, paper section 2.4 / Table 1
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class HalfCarBeam:
    """Beam and half car of the paper's validation case (Table 1, from its ref. [44]).

    Suspension and tyre values are per axle.  Axles at ``front_axle_to_cm_m`` ahead
    of and ``rear_axle_to_cm_m`` behind the body's centre of mass (8.4 m spacing).
    """

    span_m: float = 32.0
    beam_mass_kgpm: float = 5.41e3
    beam_EI_nm2: float = 3.5e10
    body_mass_kg: float = 3.85e4
    body_pitch_inertia_kgm2: float = 2.466e6
    wheelset_mass_kg: float = 4330.0
    suspension_stiffness_npm: float = 2.535e6
    suspension_damping_nspm: float = 1.96e5
    tyre_stiffness_npm: float = 4.28e6
    tyre_damping_nspm: float = 9.8e4
    front_axle_to_cm_m: float = 4.2
    rear_axle_to_cm_m: float = 4.2
    g_mps2: float = 9.81

    @property
    def axle_spacing_m(self):
        return self.front_axle_to_cm_m + self.rear_axle_to_cm_m

    def static_suspension_forces_n(self):
        """Lever rule: (front, rear) suspension preloads carrying the body."""
        W = self.body_mass_kg * self.g_mps2
        a_f, a_r = self.front_axle_to_cm_m, self.rear_axle_to_cm_m
        return W * np.array([a_r, a_f]) / (a_f + a_r)

    def static_wheel_loads_n(self):
        """(front, rear) static tyre forces: suspension preload + wheelset weight."""
        return self.static_suspension_forces_n() + self.wheelset_mass_kg * self.g_mps2

    def total_weight_n(self):
        return (self.body_mass_kg + 2.0 * self.wheelset_mass_kg) * self.g_mps2


TABLE1 = HalfCarBeam()

# State vector of the coupled system (N = n_modes):
#   y[0:N]        beam modal displacements q_n (m)
#   y[N:2N]       beam modal velocities (m/s)
#   y[2N:2N+4]    vehicle displacements: z_b (m), theta (rad), z_w front, z_w rear (m)
#   y[2N+4:2N+8]  their velocities
_NV = 4


class _HalfCarSystem:
    """Right-hand side of the coupled first-order system and its contact forces.

    Scalar (one time instant) code: the per-call cost of solve_ivp's right-hand
    side dominates the run time, so the vehicle algebra is done in Python floats.
    ``on`` (front, rear) says which wheels are on the span; off it the contact
    point is the rigid road.
    """

    def __init__(self, p: HalfCarBeam, v_mps, n_modes, road_profile, road_slope):
        self.p = p
        self.v = v_mps
        self.N = n_modes
        self.k = np.arange(1, n_modes + 1) * np.pi / p.span_m  # wavenumbers n pi / L
        self.omega2 = beam_circular_frequencies_rps(p.span_m, p.beam_EI_nm2, p.beam_mass_kgpm, n_modes) ** 2
        self.inv_modal_mass = 2.0 / (p.beam_mass_kgpm * p.span_m)
        self.x0 = np.array([0.0, -p.axle_spacing_m])  # front axle at the entrance
        self.Ft0 = p.static_wheel_loads_n()
        self.road_profile = road_profile
        self.road_slope = road_slope

    def axle_positions_m(self, t):
        return self.x0 + self.v * np.asarray(t, dtype=float)[..., None]

    def event_times_s(self):
        """Times at which an axle enters (x = 0) or leaves (x = L) the span."""
        return np.sort(np.concatenate([-self.x0, self.p.span_m - self.x0]) / self.v)

    def forces(self, t, y, on):
        """Dynamic increments (compressive positive) of the suspension and tyre
        forces, front and rear, and the mode shapes at the wheels.

        ``on``: (front, rear) booleans, wheel on the span.  Returns
        ``(Fs_front, Fs_rear, Ft_front, Ft_rear, S)``, ``S`` (2, N) the mode shapes
        ``sin(k x_i)`` at the two axles.
        """
        p, N, v = self.p, self.N, self.v
        zb, th, zwf, zwr, vb, vth, vwf, vwr = y[2 * N :].tolist()
        x = self.x0 + v * t
        kx = np.multiply.outer(x, self.k)
        S = np.sin(kx)
        # rows: sin at front, rear; d/dx sin at front, rear; columns: q, q'
        (sq_f, sqd_f), (sq_r, sqd_r), (dq_f, _), (dq_r, _) = (
            np.concatenate((S, np.cos(kx) * self.k)) @ y[: 2 * N].reshape(2, N).T
        ).tolist()
        # contact point displacement (down +) and its total time derivative
        u_f, ud_f = (sq_f, sqd_f + v * dq_f) if on[0] else (0.0, 0.0)
        u_r, ud_r = (sq_r, sqd_r + v * dq_r) if on[1] else (0.0, 0.0)
        if self.road_profile is not None:
            (r_f, r_r), (dr_f, dr_r) = self.road_profile(x), self.road_slope(x)
            u_f, u_r = u_f - r_f, u_r - r_r
            ud_f, ud_r = ud_f - v * dr_f, ud_r - v * dr_r
        a_f, a_r = p.front_axle_to_cm_m, p.rear_axle_to_cm_m
        ks, cs = p.suspension_stiffness_npm, p.suspension_damping_nspm
        kt, ct = p.tyre_stiffness_npm, p.tyre_damping_nspm
        Fsf = ks * (zb + a_f * th - zwf) + cs * (vb + a_f * vth - vwf)
        Fsr = ks * (zb - a_r * th - zwr) + cs * (vb - a_r * vth - vwr)
        Ftf = kt * (zwf - u_f) + ct * (vwf - ud_f)
        Ftr = kt * (zwr - u_r) + ct * (vwr - ud_r)
        return Fsf, Fsr, Ftf, Ftr, S

    def rhs(self, t, y, on):
        p, N = self.p, self.N
        Fsf, Fsr, Ftf, Ftr, S = self.forces(t, y, on)
        acc = [
            -(Fsf + Fsr) / p.body_mass_kg,
            -(p.front_axle_to_cm_m * Fsf - p.rear_axle_to_cm_m * Fsr) / p.body_pitch_inertia_kgm2,
            (Fsf - Ftf) / p.wheelset_mass_kg,
            (Fsr - Ftr) / p.wheelset_mass_kg,
        ]
        # generalised forces of the total tyre forces of the wheels on the span
        Ft_on = [(self.Ft0[0] + Ftf) * on[0], (self.Ft0[1] + Ftr) * on[1]]
        qdd = self.inv_modal_mass * (Ft_on @ S) - self.omega2 * y[:N]
        return np.concatenate((y[N : 2 * N], qdd, y[2 * N + _NV :], acc))

    def initial_state(self):
        """Static equilibrium at t = 0: beam at rest and undeformed, every spring at
        its static preload with the wheels on the road profile."""
        y0 = np.zeros(2 * self.N + 2 * _NV)
        if self.road_profile is not None:
            zw = -self.road_profile(self.x0)  # wheel follows the elevation, down +
            theta = (zw[0] - zw[1]) / self.p.axle_spacing_m
            y0[2 * self.N : 2 * self.N + _NV] = [zw[0] - self.p.front_axle_to_cm_m * theta, theta, zw[0], zw[1]]
        return y0


def halfcar_on_beam(
    speed_kmh,
    n_modes=16,
    rtol=1e-10,
    atol=1e-10,
    t_end_s=None,
    dt_out_s=1e-3,
    params=TABLE1,
    road_profile=None,
    road_slope=None,
    method="DOP853",
):
    """Half car crossing the simply supported beam: coupled modal ODE, solve_ivp.

    The vehicle starts in static equilibrium with its FRONT axle at the bridge
    entrance (``x = 0``, ``t = 0``; the rear axle 8.4 m behind on the rigid approach)
    and runs at constant speed.  ``t_end_s`` defaults to the moment the REAR axle
    leaves the span (``(L + 8.4 m) / v``); a later end time adds free vibration of
    the beam (and of the vehicle on the rigid exit road).

    The integration is split at the axle entry/exit times (front enters 0, rear
    enters 8.4/v, front leaves L/v, rear leaves (L + 8.4)/v), where the contact
    forces on the beam switch on and off; within a piece the right-hand side is
    smooth.  Output on a uniform grid of step ``dt_out_s`` (plus ``t_end_s``) from
    the dense output of each piece.

    ``road_profile(x)`` / ``road_slope(x)`` (vectorised callables, elevation upward
    positive, defined on and off the span): the tyre deflection then includes
    ``r(x_i)`` and its rate ``v r'(x_i)``; the initial state is the static
    equilibrium on the profile.  Both or neither.

    Modal convergence (Table 1, max over the crossing of
    ``|w_mid(n) - w_mid(2n)| / max w_mid(2n)``, 0.1 ms output, docs/reference_vbi.md):

    ======  =========  =========  =========  =========
    km/h    n = 4      n = 8      n = 16     n = 32
    ======  =========  =========  =========  =========
    120     1.19e-3    1.64e-4    1.71e-5    1.95e-6
    160     1.12e-3    1.62e-4    1.65e-5    1.90e-6
    ======  =========  =========  =========  =========

    The default n_modes = 16 is within 0.002 % of the converged history (the bound
    asked for is 0.05 %, which 8 modes already meet).  Tolerances: rtol = atol =
    1e-12 changes the 16-mode history by < 3e-9 of the peak.

    Returns a dict (all arrays over the nt output times):
      ``t_s`` (nt,); ``midspan_deflection_m`` (nt,, down +);
      ``contact_forces_n`` (nt, 2) total tyre forces (front, rear), compressive +,
      static wheel load included; ``axle_positions_m`` (nt, 2);
      ``body_heave_m``, ``body_pitch_rad`` (nt,); ``wheelset_heave_m`` (nt, 2);
      ``modal_displacements_m``, ``modal_velocities_mps`` (nt, n_modes);
      ``vehicle_velocities`` (nt, 4) (m/s, rad/s, m/s, m/s);
      ``event_times_s``: entry/exit times; ``static_wheel_loads_n`` (2,).
    """
    if (road_profile is None) != (road_slope is None):
        raise ValueError("give both road_profile and road_slope, or neither")
    v = speed_kmh / 3.6
    sys_ = _HalfCarSystem(params, v, n_modes, road_profile, road_slope)
    events = sys_.event_times_s()
    if t_end_s is None:
        t_end_s = events[-1]
    breaks = np.unique(np.concatenate([[0.0], events[(events > 0.0) & (events < t_end_s)], [t_end_s]]))
    t_out = np.append(np.arange(0.0, t_end_s, dt_out_s), t_end_s)
    t_out = t_out[np.concatenate([np.diff(t_out) > 1e-12 * t_end_s, [True]])]
    y_out = np.empty((t_out.size, 2 * n_modes + 2 * _NV))
    on_out = np.empty((t_out.size, 2), dtype=bool)  # wheels on the span

    y = sys_.initial_state()
    for ta, tb in zip(breaks[:-1], breaks[1:]):
        xm = sys_.axle_positions_m(0.5 * (ta + tb))
        on = tuple(bool(o) for o in (xm > 0.0) & (xm < params.span_m))
        sol = solve_ivp(sys_.rhs, (ta, tb), y, method=method, rtol=rtol, atol=atol, dense_output=True, args=(on,))
        if not sol.success:
            raise RuntimeError(sol.message)
        sel = (t_out >= ta) & (t_out <= tb)  # a break time keeps the later piece's value
        y_out[sel] = sol.sol(t_out[sel]).T
        on_out[sel] = on
        y = sol.y[:, -1]

    N = n_modes
    Ft = np.array([sys_.forces(t, y, on)[2:4] for t, y, on in zip(t_out, y_out, on_out)])
    mid = np.sin(sys_.k * 0.5 * params.span_m)
    return {
        "t_s": t_out,
        "midspan_deflection_m": y_out[:, :N] @ mid,
        "contact_forces_n": sys_.Ft0 + Ft,
        "axle_positions_m": sys_.axle_positions_m(t_out),
        "body_heave_m": y_out[:, 2 * N],
        "body_pitch_rad": y_out[:, 2 * N + 1],
        "wheelset_heave_m": y_out[:, 2 * N + 2 : 2 * N + 4],
        "vehicle_velocities": y_out[:, 2 * N + _NV :],
        "modal_displacements_m": y_out[:, :N],
        "modal_velocities_mps": y_out[:, N : 2 * N],
        "event_times_s": events,
        "static_wheel_loads_n": sys_.Ft0.copy(),
    }


@cache
def table1_halfcar(speed_kmh, n_modes=16):
    """:func:`halfcar_on_beam` of the Table 1 half car with the default tolerances, solved once per
    process (2 to 6 s each) for the tests that compare with it; callers only read the arrays."""
    return halfcar_on_beam(speed_kmh, n_modes=n_modes)


def halfcar_on_beam_with_free_vibration(speed_kmh, free_vibration_s=2.0, **kwargs):
    """:func:`halfcar_on_beam` continued ``free_vibration_s`` after the rear axle
    leaves the span (beam in free, undamped vibration; vehicle on the rigid road)."""
    params = kwargs.get("params", TABLE1)
    t_exit = (params.span_m + params.axle_spacing_m) / (speed_kmh / 3.6)
    return halfcar_on_beam(speed_kmh, t_end_s=t_exit + free_vibration_s, **kwargs)
