"""Road roughness: ISO 8608 PSD, synthesis statistics, track models, plots, CLI.

Statistical tolerances are derived from the synthesis: with deterministic amplitudes
a_k and random phases, a band estimate built from K_eff = (sum a_k^2)^2 / sum a_k^4
independent harmonics (times the number of seeds) has a real-coherence standard
deviation sqrt((1 - c^2) / (2 K_eff)); tests allow 4 such sigmas.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.integrate import quad, trapezoid
from scipy.signal import csd, welch

from tivbi.cli import main
from tivbi.roughness import (
    LoheZeheleinCoherence,
    MeasuredRoughness,
    RoadPSD,
    Roughness,
    grade_gd0_m3,
    isotropic_coherence,
    plot_grades,
)
from tivbi.roughness.harmonics import HarmonicSum

DX_M = 0.05  # sampling: Nyquist 10 cycles/m, well above the 2.83 cycles/m band edge
SEGMENT = 2**15  # 1638 m Welch segments: longer than 1/dn = 1452 m, harmonics resolved
OCTAVES = 0.011 * 2.0 ** np.arange(9)  # 8 octaves inside the 0.011-2.83 cycles/m band


def _x(points: int = 2**17) -> np.ndarray:
    return DX_M * np.arange(points)


def _lines(road: Roughness, x: np.ndarray, y_pair=(0.9, -0.9)):
    return road.profile(x, y_pair[0]), road.profile(x, y_pair[1])


def _welch_pair(a, b):
    f, paa = welch(a, fs=1 / DX_M, nperseg=SEGMENT)
    _, pbb = welch(b, fs=1 / DX_M, nperseg=SEGMENT)
    _, pab = csd(a, b, fs=1 / DX_M, nperseg=SEGMENT)
    return f, paa, pbb, pab.real


def _k_eff(road: Roughness, lo: float, hi: float) -> float:
    n = road.frequencies_cpm
    width = n[1] - n[0]
    power = road.psd_model.integral_m2(n - width / 2, n + width / 2)[(n >= lo) & (n < hi)]
    return power.sum() ** 2 / np.sum(power**2)


def test_grade_gd0_equals_iso8608_geometric_means_exactly():
    expected = {
        "A": 16e-6,
        "B": 64e-6,
        "C": 256e-6,
        "D": 1024e-6,
        "E": 4096e-6,
        "F": 16384e-6,
        "G": 65536e-6,
        "H": 262144e-6,
    }
    for grade, gd0 in expected.items():
        assert grade_gd0_m3(grade) == pytest.approx(gd0, rel=1e-15)
        assert RoadPSD.from_grade(grade)(0.1) == pytest.approx(gd0, rel=1e-15)
    psd = RoadPSD.from_grade("C")
    assert psd(0.2) == pytest.approx(256e-6 / 4, rel=1e-15)  # w = 2: Gd(2 n0) = Gd(n0)/4
    assert psd(0.005) == 0.0 and psd(3.0) == 0.0  # outside the 0.011-2.83 band


def test_harmonic_sum_matches_direct_cosine_sum_within_1e_9_of_rms():
    rng = np.random.default_rng(3)
    for count in (4096, 1001):
        c = rng.standard_normal(count) + 1j * rng.standard_normal(count)
        series = HarmonicSum(c, 0.011, 2.819 / count)
        x = np.concatenate([rng.uniform(-500.0, 2.0e4, 1500), [0.0]])
        direct = np.cos(2 * np.pi * np.outer(x, series.frequencies_cpm[:count]) + np.angle(c)) @ np.abs(c)
        rms = np.sqrt(np.sum(np.abs(c) ** 2) / 2)
        assert np.max(np.abs(series(x) - direct)) < 1e-9 * rms


def test_profile_of_1e6_points_evaluates_in_under_5_s():
    road = Roughness("B", "3d", seed=1)
    x = np.random.default_rng(0).uniform(0.0, 1.0e4, 1_000_000)
    start = time.perf_counter()
    r = road.profile(x, 0.9)
    elapsed = time.perf_counter() - start
    assert r.shape == x.shape and np.all(np.isfinite(r))
    assert elapsed < 5.0  # about 0.3 s on one core; the limit allows a loaded machine


@pytest.mark.parametrize("tracks", ["2d", "3d", "coherent", "surface"])
def test_welch_psd_averaged_over_seeds_within_10pct_of_target_per_octave(tracks):
    x = _x(2**18)
    lines = (0.9, -0.9) if tracks != "surface" else (0.0, -7.3)
    seeds = range(4)
    total = [0.0, 0.0]
    for seed in seeds:
        road = Roughness("B", tracks, seed=seed)
        for i, y in enumerate(lines):
            f, p = welch(road.profile(x, y), fs=1 / DX_M, nperseg=SEGMENT)
            total[i] = total[i] + p / len(seeds)
    for lo, hi in zip(OCTAVES[:-1], OCTAVES[1:]):
        band = (f >= lo) & (f < hi)
        target = road.psd_model.integral_m2(lo, hi)
        for estimate in total:
            assert estimate[band].mean() * (hi - lo) == pytest.approx(target, rel=0.10), (lo, hi)


@pytest.mark.parametrize("tracks", ["2d", "3d", "surface"])
def test_profile_variance_equals_integral_of_gd_within_5pct(tracks):
    road = Roughness("C", tracks, seed=11)
    x = _x(2**18)  # 13 km, about 9 x the 1.45 km repeat length
    for y in (0.9, -0.9):
        assert np.var(road.profile(x, y)) == pytest.approx(road.psd_model.variance_m2, rel=0.05)
    # the band integral itself: Gd(n0) n0^2 (1/n1 - 1/n2) for w = 2
    assert road.psd_model.variance_m2 == pytest.approx(256e-6 * 0.01 * (1 / 0.011 - 1 / 2.83), rel=1e-12)


def test_same_seed_gives_bit_identical_profiles():
    x = np.linspace(-50.0, 500.0, 5001)
    for tracks in ("2d", "3d", "coherent", "surface"):
        a, b = Roughness("B", tracks, seed=42), Roughness("B", tracks, seed=42)
        assert np.array_equal(a.profile(x, 0.9), b.profile(x, 0.9))
        assert np.array_equal(a.profile(x, -0.9), b.profile(x, -0.9))


def test_different_seeds_correlation_within_4_sigma_of_zero():
    x = _x(2**18)
    pairs = 12
    sigma = 1.0 / np.sqrt(2.0 * _k_eff(Roughness("B", "3d", seed=0), 0.0, 10.0))
    rho = [
        np.corrcoef(Roughness("B", "3d", seed=s).profile(x, 0.9), Roughness("B", "3d", seed=s + 100).profile(x, 0.9))[
            0, 1
        ]
        for s in range(pairs)
    ]
    assert np.max(np.abs(rho)) < 4 * sigma
    assert abs(np.mean(rho)) < 4 * sigma / np.sqrt(pairs)


def test_2d_left_track_equals_right_track_exactly():
    road = Roughness("C", "2d", seed=5)
    x = np.linspace(0.0, 300.0, 6001)
    left, right = road.track_profiles(x)
    assert np.array_equal(left, right)
    assert np.array_equal(road.profile(x, 12.0), left)  # '2d' ignores y


def test_tracks_are_picked_by_the_side_of_the_lane_centre():
    road = Roughness("B", "3d", seed=2, lane_center_m=3.5, track_m=2.0)
    x = np.linspace(0.0, 50.0, 101)
    left, right = road.track_profiles(x)
    assert np.array_equal(road.profile(x, 4.5), left)
    assert np.array_equal(road.profile(x, 3.5), left)  # y == centre reads the left track
    assert np.array_equal(road.profile(x, 2.6), right)
    assert np.max(np.abs(left - right)) > 1e-3  # independent tracks differ by mm
    with pytest.raises(ValueError, match="y=6.0 m"):
        road.profile(x, 6.0)


def _band_coherence(tracks: str, y_pair, seeds=range(16), **options):
    """Seed-averaged real coherence per octave, its model value and its 1-sigma scatter."""
    x = _x()
    sums = None
    for seed in seeds:
        road = Roughness("B", tracks, seed=seed, **options)
        f, *spectra = _welch_pair(*_lines(road, x, y_pair))
        sums = spectra if sums is None else [s + t for s, t in zip(sums, spectra)]
    paa, pbb, pab = sums
    d = abs(y_pair[0] - y_pair[1])
    model = road.coherence_model(f) if tracks != "surface" else road.coherence_model(f, separation_m=d)
    rows = []
    for lo, hi in zip(OCTAVES[:-1], OCTAVES[1:]):
        band = (f >= lo) & (f < hi)
        estimate = pab[band].sum() / np.sqrt(paa[band].sum() * pbb[band].sum())
        expected = np.sum(model[band] * road.psd(f[band])) / np.sum(road.psd(f[band]))
        sigma = np.sqrt((1 - expected**2) / (2 * len(seeds) * _k_eff(road, lo, hi)))
        rows.append((lo, estimate, expected, sigma))
    return rows


def test_3d_track_coherence_within_4_sigma_of_zero():
    for lo, estimate, expected, sigma in _band_coherence("3d", (0.9, -0.9)):
        assert expected == 0.0
        assert abs(estimate) < 4 * sigma, (lo, estimate, sigma)


def test_coherent_track_coherence_follows_lohe_zehelein_within_4_sigma():
    rows = _band_coherence("coherent", (0.9, -0.9))
    for lo, estimate, expected, sigma in rows:
        assert abs(estimate - expected) < 4 * sigma, (lo, estimate, expected, sigma)
    assert rows[0][2] > 0.95 and rows[-1][2] < 0.01  # the model spans coherent to independent


def test_surface_coherence_between_lines_1p8_m_apart_follows_isotropy_within_4_sigma():
    rows = _band_coherence("surface", (0.0, 1.8))
    for lo, estimate, expected, sigma in rows:
        assert abs(estimate - expected) < 4 * sigma, (lo, estimate, expected, sigma)
    assert rows[0][2] == pytest.approx(0.95, abs=0.03)  # long waves: lines nearly equal


def test_isotropic_coherence_closed_form_matches_direction_integral_within_1e_7():
    # gamma(n, d) = E[cos(2 pi n tan(psi) d)], p(psi) ~ cos^(w-1) psi on (-pi/2, pi/2)
    for w in (2.0, 2.5):
        norm = quad(lambda p: np.cos(p) ** (w - 1), -np.pi / 2, np.pi / 2)[0]
        for n in (0.02, 0.1, 0.5):
            integrand = lambda p: np.cos(p) ** (w - 1) * np.cos(2 * np.pi * n * np.tan(p) * 1.8)  # noqa: E731
            numeric = 2 * quad(integrand, 0, np.pi / 2, limit=2000)[0] / norm
            assert isotropic_coherence(n, 1.8, w) == pytest.approx(numeric, abs=1e-7)
    x = 2 * np.pi * 0.1 * 1.8
    from scipy.special import k1

    assert isotropic_coherence(0.1, 1.8) == pytest.approx(x * k1(x), rel=1e-12)  # w = 2: X K1(X)


def test_lohe_zehelein_coherence_matches_chrono_formula_for_grade_b():
    xi = LoheZeheleinCoherence.for_grade("B")
    omega = 2 * np.pi * 0.1
    assert xi(0.1, 1.8) == pytest.approx((1 + (omega * 1.8 / 5.3) ** 2) ** -2.2, rel=1e-14)
    # by hand: Omega b / Omega_p = 0.62832 * 1.8 / 5.3 = 0.21339; (1 + 0.045535)^-2.2 = 0.90668
    assert xi(0.1, 1.8) == pytest.approx(0.90668, abs=1e-5)


def test_slope_matches_central_difference_within_1e_6_relative():
    h = 1e-4
    x = np.linspace(3.0, 80.0, 400)
    for tracks in ("3d", "surface"):
        road = Roughness("B", tracks, seed=4)
        numeric = (road.profile(x + h, -0.9) - road.profile(x - h, -0.9)) / (2 * h)
        exact = road.slope(x, -0.9)
        assert np.max(np.abs(numeric - exact)) < 1e-6 * np.max(np.abs(exact))


def test_contact_patch_average_equals_numerical_moving_average_within_1e_6():
    b = 0.25
    plain = Roughness("C", "3d", seed=9)
    patched = Roughness("C", "3d", seed=9, patch_m=b)
    x = np.linspace(10.0, 20.0, 21)
    s = np.linspace(-b / 2, b / 2, 2001)
    moving = trapezoid(plain.profile(x[:, None] + s[None, :], 0.9), s, axis=1) / b
    assert np.max(np.abs(patched.profile(x, 0.9) - moving)) < 1e-6 * np.std(moving)
    # PSD of the filtered profile: Gd sinc^2(n b); at n = 2 cycles/m sinc(0.5)^2 = 4/pi^2
    assert patched.psd(2.0) == pytest.approx(plain.psd(2.0) * 4 / np.pi**2, rel=1e-12)


def test_measured_csv_profile_interpolates_and_averages_exactly(tmp_path):
    x = np.arange(0.0, 10.01, 0.5)
    path = tmp_path / "road.csv"
    np.savetxt(path, np.column_stack([x, 3 * x + 2, x**2]), delimiter=",", header="x_m,left_m,right_m", comments="")
    road = MeasuredRoughness.from_csv(path)
    xq = np.array([1.25, 4.75])
    assert road.profile(xq, 0.9) == pytest.approx(3 * xq + 2, abs=1e-12)
    assert road.profile(xq, -0.9) == pytest.approx(xq**2 + 0.25**2, abs=1e-12)  # chord: +h^2/4, h=0.5
    assert road.slope(xq, 0.9) == pytest.approx([3.0, 3.0], abs=1e-12)
    patched = MeasuredRoughness.from_csv(path, patch_m=1.0)
    assert patched.profile(xq, 0.9) == pytest.approx(3 * xq + 2, abs=1e-12)  # linear: unchanged
    # chord of x^2 averaged over [x-0.5, x+0.5]: x^2 + 1/12 + h^2/6 (h = 0.5 on whole cells)
    assert patched.profile([5.0], -0.9) == pytest.approx([25.0 + 1 / 12 + 0.25 / 6], abs=1e-12)
    with pytest.raises(ValueError, match="outside the measured record"):
        patched.profile([9.8], 0.9)


def test_measured_psd_of_exported_synthetic_road_within_15pct_per_octave(tmp_path):
    synthetic = Roughness("B", "3d", seed=8)
    x = _x(2**17)
    left, right = synthetic.track_profiles(x)
    path = tmp_path / "synthetic.csv"
    np.savetxt(path, np.column_stack([x, left, right]), delimiter=",")
    measured = MeasuredRoughness.from_csv(path)
    f = np.linspace(0.05, 2.8, 20000)
    for lo, hi in zip(OCTAVES[3:-1], OCTAVES[4:]):  # 0.088-2.82: >= 18 Welch bins per octave
        band = (f >= lo) & (f < hi)
        assert measured.psd(f[band]).mean() == pytest.approx(synthetic.psd(f[band]).mean(), rel=0.15)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(grade="Z"), "grade='Z'.*accepted: A, B, C"),
        (dict(tracks="4d"), "tracks='4d'.*accepted: 2d, 3d, coherent, surface"),
        (dict(seed=-3), "seed=-3 must be a non-negative integer"),
        (dict(seed=1.5), "seed=1.5"),
        (dict(seed=True), "seed=True"),
        (dict(band_cpm=(0.5, 0.1)), "band_cpm=.*0 < n1 < n2"),
        (dict(band_cpm=(0.0, 2.0)), "band_cpm"),
        (dict(n_harmonics=8), "n_harmonics=8 must be an integer >= 16"),
        (dict(grade="F", tracks="coherent"), "classes A, B, C, D, E only"),
        (dict(coherence=LoheZeheleinCoherence(5.3, 2.2)), "applies to tracks='coherent' only"),
        (dict(patch_m=-0.1), "patch_m = -0.1"),
        (dict(waviness=0.0), "waviness = 0.0"),
    ],
)
def test_bad_roughness_inputs_raise_value_error_naming_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Roughness(**kwargs)


def test_profile_without_y_on_two_track_model_raises_value_error():
    with pytest.raises(ValueError, match="needs y"):
        Roughness("A", "3d").profile([0.0, 1.0])


def _png_is_nontrivial(path) -> None:
    from matplotlib.image import imread

    assert path.stat().st_size > 20_000
    image = imread(path)
    assert image.shape[0] > 400 and image.shape[1] > 600
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_plot_grades_writes_fig3_like_png_in_one_call(tmp_path):
    path = tmp_path / "fig3.png"
    fig = plot_grades(("A", "B", "C"), tracks="3d", seed=7, path=path)
    assert len(fig.axes) == 3
    _png_is_nontrivial(path)
    # the curves drawn are the profiles: grade C panel's left line equals its left track (mm)
    line = fig.axes[2].get_lines()[0]
    x, y_mm = line.get_data()
    assert y_mm == pytest.approx(1e3 * Roughness("C", "3d", seed=9).profile(x, 0.9), abs=1e-9)


def test_cli_roughness_writes_png_and_rejects_bad_grade_with_exit_2(tmp_path, capsys):
    path = tmp_path / "cli.png"
    assert main(["roughness", "--grades", "A,B,C", "--out", str(path)]) == 0
    _png_is_nontrivial(path)
    assert main(["roughness", "--grades", "A,Q", "--out", str(tmp_path / "bad.png")]) == 2
    assert "grade='Q'" in capsys.readouterr().err
