"""Explicit integration in Taichi kernels (tivbi.vbi.explicit, explicit_kernels,
tivbi.fem.operator's chunked stiffness, tivbi.fem.renumber): the fused step
against the previous NumPy loop (kept here as the reference), renumbering
invariance, energy conservation, blow-up detection, the stable-step report."""

import numpy as np
import pytest

from tivbi import presets
from tivbi.errors import ExplicitInstabilityError
from tivbi.fem import Model, ShellSection
from tivbi.pipeline import bridge_of, simulate_case
from tivbi.presets import case
from tivbi.presets.beam import beam_bridge
from tivbi.vbi import DeckSurface, explicit
from tivbi.vbi.contact import ContactHistory, contact_history
from tivbi.vbi.deck import DeckPoints
from tivbi.vbi.newmark import Histories
from tivbi.vbi.simulate import _roads, traffic_of

HISTORIES = ("deck_m", "deck_acceleration_m_s2", "vehicle_dofs", "vehicle_accelerations", "force_n")


def reference_integrate(system, outputs, rayleigh, contact) -> Histories:
    """The previous explicit integrator (NumPy passes around one Taichi K u per
    step), unchanged but for its checks: the reference the kernels must reproduce."""
    model = system.model
    dt = contact.dt_s
    minv = system.inverse_lumped_mass()
    mdiag = system.lumped_mass_diagonal()
    op = model.stiffness_operator()
    alpha, beta = rayleigh
    n_steps, n_w = contact.n_steps, len(contact.tyre_k)
    k, c, ps, L = contact.tyre_k, contact.tyre_c, contact.static_load_n, contact.L
    pts = contact.points
    mv_inv = np.linalg.inv(contact.M)
    cv = c * contact.speed_x_m_s
    u = np.zeros((model.n_nodes, 6))
    v = np.zeros_like(u)
    y = contact.initial_vehicle_state()
    yv = np.zeros_like(y)

    def accelerations(j, u, v, y, yv):
        flat_u, flat_v = u.ravel(), v.ravel()
        w, ws = pts.weights[j], pts.slopes[j]
        d = pts.dofs[j]
        s = np.einsum("wk,wk->w", w, flat_u[d])
        sd = np.einsum("wk,wk->w", w, flat_v[d])
        ss = np.einsum("wk,wk->w", ws, flat_u[d])
        road, rate = contact.road_m[j], contact.road_rate_m_s[j]
        dyn = k * (s + road) + c * (sd + rate) + cv * ss
        force = ps + dyn - k * (L @ y) - c * (L @ yv)
        f = np.zeros(6 * model.n_nodes)
        np.add.at(f, d.ravel(), -(w * force[:, None]).ravel())
        f = f.reshape(-1, 6)
        ku = op.apply(u + beta * v) if beta else op.apply(u)
        a = minv * (f - ku - alpha * mdiag * v)
        ya = mv_inv @ (L.T @ dyn - contact.K @ y - contact.C @ yv)
        return a, ya, force

    out = Histories.zeros(n_steps, len(outputs.weights), len(y), n_w)
    a, ya, force = accelerations(0, u, v, y, yv)
    out.vehicle_dofs[0], out.force_n[0] = y, force
    for j in range(1, n_steps + 1):
        v += 0.5 * dt * a
        yv += 0.5 * dt * ya
        u += dt * v
        y = y + dt * yv
        a, ya, force = accelerations(j, u, v, y, yv)
        v += 0.5 * dt * a
        yv += 0.5 * dt * ya
        out.deck_m[j] = outputs.deflection(u.ravel())
        out.deck_acceleration_m_s2[j] = outputs.deflection(a.ravel())
        out.vehicle_dofs[j], out.force_n[j] = y, force
        out.vehicle_accelerations[j] = ya
    return out


def _relative_errors(a: Histories, b: Histories) -> dict:
    return {
        name: float(np.abs(getattr(a, name) - getattr(b, name)).max() / np.abs(getattr(a, name)).max())
        for name in HISTORIES
    }


def _girder_setup(model, deck, case, steps, stable):
    traffic = traffic_of(case, deck.x_range_m)
    t = 0.8 * stable * np.arange(steps + 1)
    contact = contact_history(deck, traffic, _roads(case, traffic), t)
    outputs = deck.points(np.array([15.0, 10.0, 2.0]), np.array([0.0, 2.0, -1.0]))
    return contact, outputs


@pytest.fixture(scope="module")
def girder():
    """The default mesh (h = 0.5 m), a truck at 120 km/h whose front axle rolls onto
    the deck during 400 steps of 0.8 x the stable step, 3D grade A road."""
    case = presets.case("paper", h=0.5, speed_kmh=120, fields={"analysis.approach_m": 0.05})
    bridge = bridge_of(case.bridge)
    system = bridge.model.system()
    stable = explicit.stable_step_s(system, safety=1.0)
    contact, outputs = _girder_setup(bridge.model, bridge.deck, case, 400, stable)
    assert np.abs(contact.points.weights).max() > 0  # a wheel is on the deck
    return dict(case=case, bridge=bridge, system=system, stable=stable, contact=contact, outputs=outputs)


@pytest.mark.parametrize("rayleigh", [(0.0, 0.0), (0.5, 1.0e-7)], ids=["undamped", "rayleigh"])
def test_fused_kernels_reproduce_the_previous_numpy_loop_to_1e_minus_10_relative_on_the_default_mesh(girder, rayleigh):
    g = girder
    ref = reference_integrate(g["system"], g["outputs"], rayleigh, g["contact"])
    new = explicit.integrate(
        explicit.ExplicitBridge(g["system"], g["outputs"], rayleigh, g["stable"], state_every=0), g["contact"]
    )
    assert np.abs(ref.deck_m).max() > 1e-8  # the deck moved
    errors = _relative_errors(ref, new)
    assert max(errors.values()) < 1e-10, errors


def test_fused_kernels_are_deterministic_and_on_step_gets_user_numbered_states(girder):
    g = girder
    states = {}

    def on_step(j, u):
        if u is not None:
            states[j] = u

    bridge = explicit.ExplicitBridge(g["system"], g["outputs"], (0.0, 0.0), g["stable"], state_every=100)
    a = explicit.integrate(bridge, g["contact"], on_step=on_step)
    b = explicit.integrate(bridge, g["contact"])
    for name in HISTORIES:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert sorted(states) == [100, 200, 300, 400]
    # the state handed over is in the user's numbering: the outputs evaluate on it
    np.testing.assert_allclose(g["outputs"].deflection(states[400].ravel()), a.deck_m[400], rtol=1e-12, atol=0)


def _shuffled_twin(model, rng):
    """The same model with its nodes numbered at random: new id = perm[old id]."""
    perm = rng.permutation(model.n_nodes)
    inv = np.argsort(perm)
    twin = Model(model.nodes[inv])
    shells = model.shells
    for sid, section in enumerate(shells.sections):
        for tag in dict.fromkeys(shells.tags):
            sel = (shells.section_index == sid) & (np.asarray(shells.tags) == tag)
            if sel.any():
                twin.add_shells(perm[shells.connectivity[sel]], section, tag=tag)
    trusses = model.trusses
    for sid, section in enumerate(trusses.sections):
        sel = trusses.section_index == sid
        if sel.any():
            twin.add_trusses(perm[trusses.connectivity[sel]], section, tag=trusses.tags[0])
    fixed = model.fixed
    for dof in range(6):
        nodes = np.flatnonzero(fixed[:, dof])
        if len(nodes):
            twin.fix(perm[nodes], dofs=(dof,))
    return twin, perm


def test_renumbering_leaves_ku_in_user_numbering_unchanged_to_1e_minus_12():
    rng = np.random.default_rng(3)
    model = presets.bridge("paper", h=1.0)
    u = rng.standard_normal((model.n_nodes, 6))
    reference = model.stiffness_operator().apply(u)  # element by element, no renumbering
    scale = np.abs(reference).max()
    for renumber in (True, False):
        ku = model.stiffness_operator(renumber=renumber).apply(u)
        assert np.abs(ku - reference).max() < 1e-12 * scale
    twin, perm = _shuffled_twin(model, rng)
    u_twin = np.empty_like(u)
    u_twin[perm] = u
    ku_twin = twin.stiffness_operator().apply(u_twin)
    assert np.abs(ku_twin[perm] - reference).max() < 1e-12 * scale
    # beams, trusses and springs (the validation beam, supports on springs)
    beam = beam_bridge([32.0], 3.5e10, 5410.0, 1.0)
    beam.add_springs([0], "ux", 1.0e8)
    ub = rng.standard_normal((beam.n_nodes, 6))
    ref_b = beam.stiffness_operator().apply(ub)
    assert np.abs(beam.stiffness_operator().apply(ub) - ref_b).max() < 1e-12 * np.abs(ref_b).max()


def test_renumbering_leaves_the_explicit_histories_unchanged_to_1e_minus_12():
    """The girder (h = 1 m) with its own node order, without renumbering, and a
    twin whose nodes are numbered at random: the same histories."""
    case = presets.case("paper", h=1.0, speed_kmh=120, fields={"analysis.approach_m": 0.05})
    model = presets.bridge("paper", h=1.0)
    twin, _ = _shuffled_twin(model, np.random.default_rng(5))
    stable = explicit.stable_step_s(model.system(), safety=1.0)
    runs = []
    for m, renumber in ((model, True), (model, False), (twin, True)):
        deck = DeckSurface(m)
        contact, outputs = _girder_setup(m, deck, case, 300, stable)
        runs.append(
            explicit.integrate(
                explicit.ExplicitBridge(m.system(), outputs, (0.0, 0.0), stable, state_every=0, renumber=renumber),
                contact,
            )
        )
    assert np.abs(runs[0].deck_m).max() > 1e-9
    for other in runs[1:]:
        errors = _relative_errors(runs[0], other)
        assert max(errors.values()) < 1e-12, errors


def _plate(n=8, size=1.0, t=0.05):
    """Simply supported steel plate, n x n shells."""
    x = np.linspace(0.0, size, n + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    nodes = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    i = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    m = Model(nodes)
    m.add_shells(
        np.stack([i, i + n + 1, i + n + 2, i + 1], axis=-1), ShellSection(E=2.1e11, nu=0.3, t=t, rho=7850.0), tag="deck"
    )
    edge = np.flatnonzero((X.ravel() == 0) | (X.ravel() == size) | (Y.ravel() == 0) | (Y.ravel() == size))
    m.fix(edge, dofs=("ux", "uy", "uz"))
    return m


def _free_contact(model, n_steps, dt):
    """A contact history whose one wheel never touches the bridge (free vibration)."""
    z = np.zeros((n_steps + 1, 1, 4))
    points = DeckPoints(z.astype(np.int64), z.copy(), z.copy(), np.zeros((n_steps + 1, 1), dtype=bool))
    one = np.ones((1, 1))
    return ContactHistory(
        t_s=dt * np.arange(n_steps + 1),
        dt_s=dt,
        points=points,
        road_m=np.zeros((n_steps + 1, 1)),
        road_rate_m_s=np.zeros((n_steps + 1, 1)),
        speed_x_m_s=np.zeros(1),
        wheel_x_m=np.full((n_steps + 1, 1), -1e3),
        wheel_y_m=np.zeros(1),
        M=one,
        C=0 * one,
        K=one,
        L=one,
        tyre_k=np.ones(1),
        tyre_c=np.zeros(1),
        static_load_n=np.zeros(1),
    )


def _released_plate(n_steps, dt_factor, in_plane=False):
    m = _plate()
    system = m.system()
    centre = np.argmin(np.linalg.norm(m.nodes - [0.5, 0.5, 0.0], axis=1))
    off = np.argmin(np.linalg.norm(m.nodes - [0.25, 0.375, 0.0], axis=1))
    loads = np.zeros((m.n_nodes, 6))
    loads[:, 2] = -1.0e3  # a uniform pressure, as nodal loads
    if in_plane:  # the membrane modes (the highest; decoupled from bending in a flat plate) move too
        loads[off, :2] = 1.0e6, -5.0e5
    u0 = m.solve_static(loads)
    stable = explicit.stable_step_s(system, safety=1.0)
    outputs = DeckPoints(
        np.array([[6 * centre + 2] * 4]), np.array([[1.0, 0, 0, 0]]), np.zeros((1, 4)), np.ones(1, dtype=bool)
    )
    return m, system, u0, stable, outputs, _free_contact(m, n_steps, dt_factor * stable)


def test_undamped_free_vibration_from_a_static_deflection_keeps_total_energy_within_0p1pct_over_10000_steps():
    """E = 1/2 v^T M v + 1/2 u^T K u with v_n = (u_{n+1} - u_{n-1}) / 2 dt stays within
    0.1 % of the released strain energy, without drift; the central-difference
    invariant 1/2 v_{n-1/2}^T M v_{n+1/2} + 1/2 u_n^T K u_n is constant to roundoff."""
    n_steps = 10_000
    m, system, u0, stable, outputs, contact = _released_plate(n_steps, 0.8)
    states = []
    bridge = explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, initial_u=u0, state_every=1)
    hist = explicit.integrate(bridge, contact, on_step=lambda j, u: states.append(u))
    u = np.concatenate([u0[None], np.array(states)]).reshape(n_steps + 1, -1)
    assert np.abs(hist.deck_m[1:, 0] - u[1:, outputs.dofs[0, 0]]).max() < 1e-15
    K, mass = m.stiffness(), m.mass(lumped=True).diagonal() * system.free_mask().ravel()
    dt = contact.dt_s
    idx = np.arange(1, n_steps, 10)
    strain = 0.5 * np.einsum("si,si->s", u[idx], (K @ u[idx].T).T)
    vel = (u[idx + 1] - u[idx - 1]) / (2 * dt)
    energy = 0.5 * np.einsum("si,i,si->s", vel, mass, vel) + strain
    e0 = 0.5 * u0.ravel() @ (K @ u0.ravel())
    assert np.abs(energy / e0 - 1.0).max() < 1e-3
    tenth = len(idx) // 10
    drift = abs(energy[-tenth:].mean() - energy[:tenth].mean()) / e0
    assert drift < 1e-4, drift
    before, after = (u[idx] - u[idx - 1]) / dt, (u[idx + 1] - u[idx]) / dt
    invariant = 0.5 * np.einsum("si,i,si->s", before, mass, after) + strain
    assert np.abs(invariant / invariant[0] - 1.0).max() < 1e-9
    assert invariant[0] == pytest.approx(e0, rel=1e-3)
    # and it did vibrate: the centre crossed zero many times
    assert np.count_nonzero(np.diff(np.sign(hist.deck_m[1:, 0]))) > 20


def test_a_step_above_the_stable_one_is_detected_as_a_blow_up_naming_the_stable_step():
    m, system, u0, stable, outputs, contact = _released_plate(3000, 1.05, in_plane=True)
    bridge = explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable_dt_s=1.0, initial_u=u0, state_every=0)
    with pytest.raises(ExplicitInstabilityError, match="blew up"):
        explicit.integrate(bridge, contact)
    with pytest.raises(ExplicitInstabilityError, match="stable step"):
        explicit.integrate(explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0), contact)


def test_stable_step_report_names_the_limiting_part_and_bounds_the_global_step(girder):
    report = explicit.stable_step_report(girder["system"])
    assert report.global_dt_s == pytest.approx(girder["stable"], rel=1e-12)
    steps = [p.stable_dt_s for p in report.parts]
    assert steps == sorted(steps)
    # Irons: omega_max <= max_e omega_e, so no part allows less than the global step... from below
    assert report.limiting.stable_dt_s <= report.global_dt_s
    assert report.limiting.stable_dt_s > 0.5 * report.global_dt_s  # and the bound is not loose
    assert {p.part for p in report.parts} >= {"top", "bottom", "web"}
    assert report.limiting.part == "web"  # 9 mm steel: the fastest membrane waves
    assert "| web |" in report.table()


def _window(g, stable, t_end, **kw):
    dt = 0.8 * stable
    traffic = traffic_of(g["case"], g["bridge"].deck.x_range_m)
    t = dt * np.arange(int(t_end / dt) + 1)
    contact = contact_history(g["bridge"].deck, traffic, _roads(g["case"], traffic), t)
    bridge = explicit.ExplicitBridge(g["system"], g["outputs"], (0.0, 0.0), stable, state_every=0, **kw)
    return t, explicit.integrate(bridge, contact)


@pytest.mark.slow  # 7-10 s each on the default mesh
def test_selective_mass_scaling_keeps_rigid_translation_mass_and_the_lowest_20_frequencies_within_0p5pct(girder):
    import scipy.sparse.linalg as spla

    system = girder["system"]
    scaling = explicit.MassScaling(beta=1.0, parts=("web",))
    ms, ml = explicit.scaled_mass(system, scaling), system.model.mass(lumped=True)
    for d in range(3):  # a rigid translation has the same inertia
        e = np.zeros((system.n_nodes, 6))
        e[:, d] = 1.0
        np.testing.assert_allclose(ms @ e.ravel(), ml @ e.ravel(), rtol=0, atol=1e-9 * ml.diagonal().max())
    K = system.stiffness
    fac = system.factor()  # K^-1 for the shift-invert (sigma = 0), factorised once
    inv = spla.LinearOperator(K.shape, matvec=fac.solve, dtype=float)
    freqs = {}
    for name, m in (("lumped", system.mass(lumped=True)), ("scaled", system.reduce(ms))):
        lam = spla.eigsh(K, 20, M=m.tocsc(), sigma=0, which="LM", OPinv=inv, tol=1e-10)[0]
        freqs[name] = np.sort(np.sqrt(np.abs(lam)))
    assert np.abs(freqs["scaled"] / freqs["lumped"] - 1).max() < 0.005
    # and it buys a longer step: the webs limit the lumped one
    gain = explicit.stable_step_s(system, 1.0, scaling) / girder["stable"]
    assert gain > 1.2


@pytest.mark.slow  # 7-10 s each on the default mesh
def test_selective_mass_scaling_run_is_stable_at_its_step_and_within_1pct_of_the_lumped_deck_history(girder):
    scaling = explicit.MassScaling(beta=1.0, parts=("web",))
    stable_s = explicit.stable_step_s(girder["system"], 1.0, scaling)
    t_l, lumped = _window(girder, girder["stable"], 0.08)
    t_s, scaled = _window(girder, stable_s, 0.08, mass_scaling=scaling)
    for o in range(lumped.deck_m.shape[1]):
        w = np.interp(t_l, t_s, scaled.deck_m[:, o])
        assert np.abs(w - lumped.deck_m[:, o]).max() < 0.01 * np.abs(lumped.deck_m[:, o]).max()


@pytest.mark.slow  # 7-10 s each on the default mesh
def test_float32_coefficients_keep_the_coupled_deck_history_within_0p1pct_of_f64(girder):
    _, f64 = _window(girder, girder["stable"], 0.05)
    _, f32 = _window(girder, girder["stable"], 0.05, precision="f32")
    assert np.abs(f32.deck_m - f64.deck_m).max() < 1e-3 * np.abs(f64.deck_m).max()
    assert np.abs(f32.force_n - f64.force_n).max() < 1e-3 * np.abs(f64.force_n).max()


def test_explicit_with_rayleigh_damping_uses_the_damped_stable_step_and_matches_implicit_within_1pct():
    c = case("validation-halfcar", damping_ratio=0.02, fields={"bridge.element_m": 2.0})
    imp, exp = simulate_case(c, "implicit"), simulate_case(c, "explicit")
    system = bridge_of(c.bridge).model.system()
    undamped = explicit.stable_step_s(system, 1.0)
    assert exp.info["dt_s"] < 0.8 * undamped  # beta K damping shortens the central-difference limit
    assert exp.midspan_deflection_m.max() == pytest.approx(imp.midspan_deflection_m.max(), rel=0.01)
