"""Mass, damping and stiffness matrices of a linear multibody vehicle, and its modes.

Degrees of freedom q (from static equilibrium, upward positive): body heave z (m),
body pitch theta (rad, nose up: a body point at x rises by x theta) where the wheels
are at several x, body roll phi (rad, left side up: a point at y rises by y phi) where
they are at several y, then one heave (m) per unsprung mass, axle by axle.  The
matrices describe the vehicle on a rigid road: they include the tyres.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tivbi.errors import InputError
from tivbi.vehicles.spec import VehicleSpec

GRAVITY_M_S2 = 9.81


@dataclass(frozen=True, eq=False)
class VehicleMode:
    """One undamped mode on a rigid road.

    ``kind``: 'bounce', 'pitch', 'roll', 'axle hop' or 'axle tramp'; ``description``
    adds the axles involved; ``energy_fractions`` splits the kinetic energy into
    'heave', 'pitch', 'roll' and 'axle 1', 'axle 2', ...; ``shape`` is M-normalised.
    """

    frequency_hz: float
    kind: str
    description: str
    shape: np.ndarray
    energy_fractions: dict


@dataclass(frozen=True, eq=False)
class Vehicle:
    """Matrices and contact data of the vehicle described by ``spec``.

    For wheel i (axle by axle, wheels in the order given): ``wheel_x_m``/``wheel_y_m``
    offsets from the CoM (m), ``wheel_axle`` its axle index, ``unsprung_dof`` the index
    of its unsprung DOF (-1 when the tyre acts on the body), ``contact_matrix[i]`` the
    row L_i with L_i q = vertical displacement of the tyre's upper end,
    ``tyre_k_n_per_m``/``tyre_c_n_s_per_m`` the tyre spring/damper to the road, and
    ``static_wheel_loads_n`` the static contact force (N, downward on the road).
    """

    spec: VehicleSpec
    dof_names: tuple[str, ...] = field(init=False)
    M: np.ndarray = field(init=False, repr=False)
    C: np.ndarray = field(init=False, repr=False)
    K: np.ndarray = field(init=False, repr=False)
    wheel_x_m: np.ndarray = field(init=False, repr=False)
    wheel_y_m: np.ndarray = field(init=False, repr=False)
    wheel_axle: np.ndarray = field(init=False, repr=False)
    unsprung_dof: np.ndarray = field(init=False, repr=False)
    contact_matrix: np.ndarray = field(init=False, repr=False)
    tyre_k_n_per_m: np.ndarray = field(init=False, repr=False)
    tyre_c_n_s_per_m: np.ndarray = field(init=False, repr=False)
    static_wheel_loads_n: np.ndarray = field(init=False, repr=False)
    modes: tuple[VehicleMode, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        spec = self.spec
        if not isinstance(spec, VehicleSpec):
            raise InputError(f"spec={spec!r} must be a VehicleSpec")
        names = ["heave_m"]
        if spec.pitch_inertia_kg_m2 is not None:
            names.append("pitch_rad")
        if spec.roll_inertia_kg_m2 is not None:
            names.append("roll_rad")
        n_body = len(names)
        wheels = [(a, axle, y) for a, axle in enumerate(spec.axles) for y in axle.wheel_y_m]
        for a, axle, y in wheels:
            if axle.unsprung_mass_kg > 0.0:
                names.append(f"unsprung_axle{a + 1}_y{y:+g}_m")
        n = len(names)
        mass = np.zeros(n)
        mass[0] = spec.body_mass_kg
        if "pitch_rad" in names:
            mass[names.index("pitch_rad")] = spec.pitch_inertia_kg_m2
        if "roll_rad" in names:
            mass[names.index("roll_rad")] = spec.roll_inertia_kg_m2
        K = np.zeros((n, n))
        C = np.zeros((n, n))
        L = np.zeros((len(wheels), n))
        unsprung = np.full(len(wheels), -1)
        next_dof = n_body
        for i, (_, axle, y) in enumerate(wheels):
            body_point = np.zeros(n)  # vertical displacement of the body above the wheel
            body_point[0] = 1.0
            if "pitch_rad" in names:
                body_point[names.index("pitch_rad")] = axle.x_m
            if "roll_rad" in names:
                body_point[names.index("roll_rad")] = y
            if axle.unsprung_mass_kg > 0.0:
                unsprung[i] = next_dof
                mass[next_dof] = axle.unsprung_mass_kg
                relative = body_point.copy()
                relative[next_dof] -= 1.0
                K += axle.suspension_stiffness_n_per_m * np.outer(relative, relative)
                C += axle.suspension_damping_n_s_per_m * np.outer(relative, relative)
                L[i, next_dof] = 1.0
                next_dof += 1
            else:
                L[i] = body_point
        kt = np.array([axle.tyre_stiffness_n_per_m for _, axle, _ in wheels])
        ct = np.array([axle.tyre_damping_n_s_per_m for _, axle, _ in wheels])
        K += L.T @ (kt[:, None] * L)
        C += L.T @ (ct[:, None] * L)
        M = np.diag(mass)
        # static equilibrium under gravity on a rigid road: K q_s = -g m (vertical DOFs)
        gravity = np.zeros(n)
        gravity[0] = -GRAVITY_M_S2 * spec.body_mass_kg
        vertical = [i for i, name in enumerate(names) if name.startswith("unsprung")]
        gravity[vertical] = -GRAVITY_M_S2 * mass[vertical]
        q_static = np.linalg.solve(K, gravity)
        loads = -kt * (L @ q_static)

        def set_(name, value):
            if isinstance(value, np.ndarray):
                value.flags.writeable = False  # frozen: the matrices cannot be edited in place
            object.__setattr__(self, name, value)

        set_("dof_names", tuple(names))
        set_("M", M)
        set_("C", C)
        set_("K", K)
        set_("wheel_x_m", np.array([axle.x_m for _, axle, _ in wheels]))
        set_("wheel_y_m", np.array([y for _, _, y in wheels]))
        set_("wheel_axle", np.array([a for a, _, _ in wheels]))
        set_("unsprung_dof", unsprung)
        set_("contact_matrix", L)
        set_("tyre_k_n_per_m", kt)
        set_("tyre_c_n_s_per_m", ct)
        set_("static_wheel_loads_n", loads)
        set_("modes", self._modes())

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def total_mass_kg(self) -> float:
        """Body plus unsprung masses (kg)."""
        return self.spec.body_mass_kg + sum(a.unsprung_mass_kg * len(a.wheel_y_m) for a in self.spec.axles)

    @property
    def weight_n(self) -> float:
        """Total weight m g (N), g = 9.81 m/s^2; equals the sum of static wheel loads."""
        return GRAVITY_M_S2 * self.total_mass_kg

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies on a rigid road (Hz), ascending."""
        return np.array([m.frequency_hz for m in self.modes])

    def _modes(self) -> tuple[VehicleMode, ...]:
        from scipy.linalg import eigh

        omega2, shapes = eigh(self.K, self.M)
        body_names = {"heave_m": "heave", "pitch_rad": "pitch", "roll_rad": "roll"}
        kinds = {"heave": "bounce", "pitch": "pitch", "roll": "roll"}
        modes = []
        for j in range(omega2.size):
            phi = shapes[:, j]
            energy = np.diag(self.M) * phi * phi
            energy /= energy.sum()
            fractions = {
                label: float(energy[self.dof_names.index(name)])
                for name, label in body_names.items()
                if name in self.dof_names
            }
            for a in range(len(self.spec.axles)):
                dofs = self.unsprung_dof[(self.wheel_axle == a) & (self.unsprung_dof >= 0)]
                if dofs.size:
                    fractions[f"axle {a + 1}"] = float(energy[dofs].sum())
            body_share = sum(fractions.get(k, 0.0) for k in ("heave", "pitch", "roll"))
            if body_share >= 0.5:
                main = max(("heave", "pitch", "roll"), key=lambda k: fractions.get(k, -1.0))
                kind = kinds[main]
                description = f"body {kind}"
            else:
                kind, description = self._axle_motion(phi, fractions)
            modes.append(
                VehicleMode(float(np.sqrt(max(omega2[j], 0.0)) / (2 * np.pi)), kind, description, phi, fractions)
            )
        return tuple(modes)

    def _axle_motion(self, phi: np.ndarray, fractions: dict) -> tuple[str, str]:
        """'axle hop' (wheels of an axle in phase) or 'axle tramp' (left against right)."""
        total = sum(v for k, v in fractions.items() if k.startswith("axle"))
        involved = [a for a in range(len(self.spec.axles)) if fractions.get(f"axle {a + 1}", 0.0) >= 0.2 * total]
        hop = tramp = 0.0
        hop_part, tramp_part = {}, {}
        for a in involved:
            on_axle = (self.wheel_axle == a) & (self.unsprung_dof >= 0)
            u = phi[self.unsprung_dof[on_axle]]
            y = self.wheel_y_m[on_axle]
            hop_part[a] = u.mean()
            tramp_part[a] = float(np.sum((y - y.mean()) * u))  # left side up: positive
            hop += u.size * u.mean() ** 2
            tramp += float(np.sum((u - u.mean()) ** 2))
        kind = "axle hop" if hop >= tramp else "axle tramp"
        labels = ", ".join(str(a + 1) for a in involved)
        if len(involved) == 1:
            return kind, f"{kind}, axle {labels}"
        part = hop_part if kind == "axle hop" else tramp_part
        signs = {np.sign(v) for v in part.values() if v != 0.0}
        return kind, f"{kind}, axles {labels} {'in phase' if len(signs) == 1 else 'out of phase'}"

    def mode_table(self) -> str:
        """One line per mode: frequency (Hz) and description."""
        return "\n".join(f"{m.frequency_hz:8.3f} Hz  {m.description}" for m in self.modes)

    def road_forces_n(self, z_road_m, zdot_road_m_s) -> np.ndarray:
        """Generalised force on the vehicle DOFs from contact-point motion (rigid-road form).

        F = L^T (k_t z + c_t z') for contact displacements z (m) and velocities z'
        (m/s), one per wheel (last axis); M q'' + C q' + K q = F.
        """
        z = np.asarray(z_road_m, dtype=float)
        zdot = np.asarray(zdot_road_m_s, dtype=float)
        return (self.tyre_k_n_per_m * z + self.tyre_c_n_s_per_m * zdot) @ self.contact_matrix

    def contact_forces_n(self, q, qdot, z_road_m, zdot_road_m_s) -> np.ndarray:
        """Force of each tyre on the road (N, downward positive), static load included.

        P_i = P_static_i + k_t (z_i - L_i q) + c_t (z'_i - L_i q'), with q, q' the
        vehicle DOFs (from static equilibrium) and z, z' the contact point's motion.
        """
        L = self.contact_matrix
        relative = np.asarray(z_road_m, dtype=float) - np.asarray(q, dtype=float) @ L.T
        relative_rate = np.asarray(zdot_road_m_s, dtype=float) - np.asarray(qdot, dtype=float) @ L.T
        return self.static_wheel_loads_n + self.tyre_k_n_per_m * relative + self.tyre_c_n_s_per_m * relative_rate

    def road_response(self, frequency_hz) -> np.ndarray:
        """Complex response of every DOF to unit harmonic road displacement at each wheel.

        Returns H with shape (n_frequencies, n_dof, n_wheels): q = H z at frequency f
        (Hz), H = (K - w^2 M + i w C)^-1 L^T diag(k_t + i w c_t).
        """
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        w = 2.0 * np.pi * f
        out = np.empty((f.size, self.n_dof, self.contact_matrix.shape[0]), dtype=complex)
        for i, omega in enumerate(w):
            dynamic = self.K - omega * omega * self.M + 1j * omega * self.C
            forcing = self.contact_matrix.T * (self.tyre_k_n_per_m + 1j * omega * self.tyre_c_n_s_per_m)
            out[i] = np.linalg.solve(dynamic, forcing)
        return out
