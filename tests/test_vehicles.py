"""Linear multibody vehicles: matrices, static loads, frequencies, FRF, presets, travel."""

from __future__ import annotations

import numpy as np
import pytest

from tivbi.vehicles import (
    GRAVITY_M_S2,
    AxleSpec,
    Traffic,
    Vehicle,
    VehicleRun,
    VehicleSpec,
    kmh_to_m_s,
    load_spec,
    load_vehicle,
    preset_names,
)

PRESETS = ("half-car-table1", "moving-force", "quarter-car", "sprung-mass", "three-axle-truck", "truck-3d-table4")


def _two_dof_frequencies_hz(m1, m2, ks, kt):
    """Hand formula: m1 on ks on m2 on kt (ground).  det(K - w^2 M) = 0 gives
    m1 m2 w^4 - (m1 (ks + kt) + m2 ks) w^2 + ks kt = 0."""
    a, b, c = m1 * m2, m1 * (ks + kt) + m2 * ks, ks * kt
    root = np.sqrt(b * b - 4 * a * c)
    return np.sqrt([(b - root) / (2 * a), (b + root) / (2 * a)]) / (2 * np.pi)


def test_preset_names_list_the_six_shipped_vehicles():
    assert preset_names() == PRESETS


@pytest.mark.parametrize("name", PRESETS)
def test_static_wheel_loads_sum_to_total_weight_within_1e_12(name):
    vehicle = load_vehicle(name)
    assert vehicle.static_wheel_loads_n.sum() == pytest.approx(vehicle.weight_n, rel=1e-12)
    assert np.all(vehicle.static_wheel_loads_n > 0)


@pytest.mark.parametrize("name", PRESETS)
def test_vehicle_matrices_are_symmetric_and_positive_definite(name):
    vehicle = load_vehicle(name)
    for matrix in (vehicle.M, vehicle.K, vehicle.C):
        assert np.array_equal(matrix, matrix.T)
    assert np.all(np.linalg.eigvalsh(vehicle.K) > 0) and np.all(np.diag(vehicle.M) > 0)
    translational = [0] + vehicle.unsprung_dof[vehicle.unsprung_dof >= 0].tolist()  # heave + unsprung
    assert np.diag(vehicle.M)[translational].sum() == pytest.approx(vehicle.total_mass_kg, rel=1e-14)


def test_table4_truck_static_loads_follow_lever_rule_within_1e_12():
    truck = load_vehicle("truck-3d-table4")
    body_weight = 24810.0 * GRAVITY_M_S2  # 243 386.1 N
    wheel_weight = 730.0 * GRAVITY_M_S2  # 7 161.3 N
    front_axle = body_weight * 1.69 / (4.56 + 1.69) + 2 * wheel_weight  # 65 811.2 + 14 322.6 N
    rear_axle = body_weight * 4.56 / (4.56 + 1.69) + 2 * wheel_weight  # 177 574.9 + 14 322.6 N
    loads = truck.static_wheel_loads_n
    assert loads[:2] == pytest.approx([front_axle / 2] * 2, rel=1e-12)
    assert loads[2:] == pytest.approx([rear_axle / 2] * 2, rel=1e-12)
    assert front_axle / 2 == pytest.approx(40067.1, abs=0.1)


def test_table4_truck_has_7_dofs_and_the_documented_frequencies_within_1_mhz():
    truck = load_vehicle("truck-3d-table4")
    assert truck.dof_names[:3] == ("heave_m", "pitch_rad", "roll_rad") and truck.n_dof == 7
    assert np.array_equal(truck.wheel_x_m, [4.56, 4.56, -1.69, -1.69])
    assert np.array_equal(truck.wheel_y_m, [0.9, -0.9, 0.9, -0.9])
    kinds = [m.kind for m in truck.modes]
    assert kinds[:3] == ["roll", "bounce", "pitch"] and sorted(kinds[3:]) == ["axle hop"] * 2 + ["axle tramp"] * 2
    documented = [1.174, 1.232, 2.066, 9.680, 9.707, 9.710, 9.767]  # docs/roughness_vehicles.md
    assert truck.frequencies_hz == pytest.approx(documented, abs=1e-3)


def test_table1_half_car_bounce_pitch_and_axle_hop_match_hand_computation_within_1e_9():
    # Symmetric axles (+/-4.2 m, equal springs): bounce and pitch decouple exactly.
    # Bounce: the in-phase motion is a quarter car with body Mv/2 = 19 250 kg on ks,
    # wheelset 4330 kg on kt.  Pitch: body I/(2 a^2) = 2.466e6/(2*4.2^2) = 69 898 kg.
    half = load_vehicle("half-car-table1")
    ks, kt, mu = 2.535e6, 4.28e6, 4330.0
    bounce, hop_in_phase = _two_dof_frequencies_hz(3.85e4 / 2, mu, ks, kt)
    pitch, hop_out_of_phase = _two_dof_frequencies_hz(2.466e6 / (2 * 4.2**2), mu, ks, kt)
    # by hand: 1.424 Hz, 6.417 Hz (bounce side); 0.756 Hz, 6.341 Hz (pitch side)
    assert [bounce, hop_in_phase, pitch, hop_out_of_phase] == pytest.approx([1.424, 6.417, 0.756, 6.341], abs=1e-3)
    modes = {m.description: m.frequency_hz for m in half.modes}
    assert modes["body bounce"] == pytest.approx(bounce, rel=1e-9)
    assert modes["body pitch"] == pytest.approx(pitch, rel=1e-9)
    assert modes["axle hop, axles 1, 2 in phase"] == pytest.approx(hop_in_phase, rel=1e-9)
    assert modes["axle hop, axles 1, 2 out of phase"] == pytest.approx(hop_out_of_phase, rel=1e-9)
    assert half.static_wheel_loads_n == pytest.approx([(3.85e4 / 2 + mu) * GRAVITY_M_S2] * 2, rel=1e-12)


def test_quarter_car_transmissibility_matches_closed_form_within_1e_10():
    car = load_vehicle("quarter-car")
    axle = car.spec.axles[0]
    mb, mu = car.spec.body_mass_kg, axle.unsprung_mass_kg
    f = np.logspace(-1, 1.7, 60)
    w = 2 * np.pi * f
    s = axle.suspension_stiffness_n_per_m + 1j * w * axle.suspension_damping_n_s_per_m
    t = axle.tyre_stiffness_n_per_m + 1j * w * axle.tyre_damping_n_s_per_m
    # mb zb'' = -S (zb - zu); mu zu'' = S (zb - zu) - T (zu - zr)  =>
    closed = s * t / ((s + t - w**2 * mu) * (s - w**2 * mb) - s**2)
    response = car.road_response(f)[:, 0, 0]
    assert np.max(np.abs(response - closed) / np.abs(closed)) < 1e-10
    assert abs(car.road_response(1e-4)[0, 0, 0]) == pytest.approx(1.0, abs=1e-6)  # quasi-static: follows
    peak = f[np.argmax(np.abs(response))]
    assert peak == pytest.approx(car.frequencies_hz[0], rel=0.15)  # resonance near body bounce


def test_sprung_mass_frequency_equals_sqrt_k_over_m_within_1e_12():
    mass = load_vehicle("sprung-mass")
    assert mass.n_dof == 1 and mass.unsprung_dof.tolist() == [-1]
    assert mass.frequencies_hz[0] == pytest.approx(np.sqrt(1.595e6 / 5750.0) / (2 * np.pi), rel=1e-12)
    assert mass.frequencies_hz[0] == pytest.approx(2.651, abs=1e-3)


@pytest.mark.parametrize("name", PRESETS)
def test_uniform_road_uplift_moves_vehicle_rigidly_within_1e_12(name):
    vehicle = load_vehicle(name)
    lift = 0.01
    q = np.zeros(vehicle.n_dof)
    q[0] = lift
    q[vehicle.unsprung_dof[vehicle.unsprung_dof >= 0]] = lift
    force = vehicle.road_forces_n(np.full(vehicle.wheel_x_m.size, lift), np.zeros(vehicle.wheel_x_m.size))
    assert np.max(np.abs(vehicle.K @ q - force)) < 1e-12 * np.max(np.abs(force))
    contact = vehicle.contact_forces_n(q, np.zeros(vehicle.n_dof), np.full(vehicle.wheel_x_m.size, lift), 0.0)
    assert contact == pytest.approx(vehicle.static_wheel_loads_n, rel=1e-12)


def test_three_axle_truck_loads_split_by_stiffness_and_balance_moments_within_1e_9():
    truck = load_vehicle("three-axle-truck")
    loads = truck.static_wheel_loads_n
    unsprung = np.array([a.unsprung_mass_kg for a in truck.spec.axles for _ in a.wheel_y_m]) * GRAVITY_M_S2
    body_share = loads - unsprung
    assert body_share.sum() == pytest.approx(22000.0 * GRAVITY_M_S2, rel=1e-12)
    assert np.sum(body_share * truck.wheel_x_m) == pytest.approx(0.0, abs=1e-9 * body_share.sum())
    assert np.sum(body_share * truck.wheel_y_m) == pytest.approx(0.0, abs=1e-9 * body_share.sum())


def test_user_toml_spec_builds_the_same_vehicle_as_the_preset(tmp_path):
    from importlib import resources

    text = (resources.files("tivbi") / "presets" / "vehicles" / "truck-3d-table4.toml").read_text()
    path = tmp_path / "my-truck.toml"
    path.write_text(text.replace('name = "truck-3d-table4"', 'name = "my-truck"'))
    mine, preset = load_vehicle(path), load_vehicle("truck-3d-table4")
    assert mine.spec.name == "my-truck"
    assert np.array_equal(mine.K, preset.K) and np.array_equal(mine.M, preset.M)


@pytest.mark.parametrize(
    "edit, message",
    [
        (("mass_kg = 24810.0", "mass_kg = -1.0"), r"body_mass_kg = -1.0: must be a finite number > 0"),
        (("roll_inertia_kg_m2 = 31496.0\n", ""), "roll_inertia_kg_m2 is required"),
        (("tyre_damping_n_s_per_m = 0.0\n", "tyre_damping = 0.0\n"), r"unknown key\(s\) \['tyre_damping'\]"),
        (("x_m = 4.56\n", ""), r"axles\[0\]: missing 'x_m'"),
        (("unsprung_mass_kg = 730.0", "unsprung_mass_kg = 0.0"), "suspension_\\* given with unsprung_mass_kg=0"),
        (("wheel_y_m = [0.9, -0.9]", "wheel_y_m = [0.9, 0.9]"), r"axles\[0\].wheel_y_m"),
        (("tyre_stiffness_n_per_m = 1972900.0", "tyre_stiffness_n_per_m = 0.0"), "tyre_stiffness_n_per_m = 0.0"),
    ],
)
def test_bad_vehicle_fields_raise_value_error_naming_the_field(tmp_path, edit, message):
    from importlib import resources

    text = (resources.files("tivbi") / "presets" / "vehicles" / "truck-3d-table4.toml").read_text()
    assert edit[0] in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(ValueError, match=message):
        load_spec(path)


def test_pitch_inertia_without_pitch_stiffness_raises_value_error():
    axle = AxleSpec(0.0, (0.0,), 0.0, tyre_stiffness_n_per_m=1e6)
    with pytest.raises(ValueError, match="pitch_inertia_kg_m2=.*no stiffness"):
        VehicleSpec("one-wheel", 1000.0, (axle,), pitch_inertia_kg_m2=50.0)
    with pytest.raises(ValueError, match="neither a preset"):
        load_vehicle("no-such-vehicle")


def test_wheel_positions_follow_eq6_for_both_directions_within_1e_12():
    truck = load_vehicle("truck-3d-table4")
    v = kmh_to_m_s(72.0)
    assert v == pytest.approx(20.0, rel=1e-15)
    east = VehicleRun(truck, v, lane_y_m=1.75, direction=1, start_x_m=-10.0)
    west = VehicleRun(truck, v, lane_y_m=-1.75, direction=-1, start_x_m=40.0)
    t = np.array([0.0, 0.5, 1.0])
    x, y = east.wheel_positions(t)
    assert x[:, 0] == pytest.approx(-10.0 + 20.0 * t + 4.56, abs=1e-12)  # front-left wheel
    assert x[:, 2] == pytest.approx(-10.0 + 20.0 * t - 1.69, abs=1e-12)
    assert y == pytest.approx([2.65, 0.85, 2.65, 0.85], abs=1e-12)
    x, y = west.wheel_positions(t)
    assert x[:, 0] == pytest.approx(40.0 - 20.0 * t - 4.56, abs=1e-12)  # front is towards -x
    assert y == pytest.approx([-2.65, -0.85, -2.65, -0.85], abs=1e-12)  # its left is towards -y
    traffic = Traffic((east, west, VehicleRun(load_vehicle("half-car-table1"), 10.0)))
    tx, ty = traffic.wheel_positions(t)
    assert tx.shape == (3, 10) and ty.shape == (10,)
    assert traffic.wheel_vehicle.tolist() == [0] * 4 + [1] * 4 + [2] * 2
    assert traffic.static_wheel_loads_n().sum() == pytest.approx(
        2 * truck.weight_n + load_vehicle("half-car-table1").weight_n, rel=1e-12
    )


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(speed_m_s=-5.0), r"speed_m_s=-5.0 must be >= 0 m/s"),
        (dict(speed_m_s=10.0, direction=0), "direction=0 must be"),
        (dict(speed_m_s=float("nan")), "speed_m_s=nan"),
    ],
)
def test_bad_travel_inputs_raise_value_error_naming_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        VehicleRun(load_vehicle("quarter-car"), **kwargs)
    with pytest.raises(ValueError, match="speed_kmh=-1"):
        kmh_to_m_s(-1)


def test_vehicle_rejects_a_non_spec():
    with pytest.raises(ValueError, match="must be a VehicleSpec"):
        Vehicle("truck")
