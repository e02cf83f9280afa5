"""Fatigue damage of a stress history: rainflow counting, EN 1993-1-9 S-N curves, Miner's rule.

Stresses are in Pa (``*_pa``); detail categories and histogram bins are named
in MPa (N/mm^2), as EN 1993-1-9 names them. One stress history is taken to be
one vehicle crossing; damage is per crossing.

Counting. :func:`rainflow_cycles` uses the ``rainflow`` package
(``rainflow.extract_cycles``), an implementation of the three-point rainflow
count of ASTM E1049-85 §5.4.4: reversals are extracted, closed cycles count
1.0 and the residue's ranges count 0.5 each (half cycles). ``rainflow`` was
chosen over ``fatpack`` because it returns ASTM's half-cycle residue with
range, mean and count directly, in pure Python with no compiled parts, while
``fatpack.find_rainflow_cycles`` returns closed cycles and the residue
separately (the residue is left for the caller to count). Zero ranges (flat
histories) are dropped.

S-N curves (EN 1993-1-9:2005 §7.1, Fig. 7.1, direct stress ranges). A detail
category is its reference fatigue strength Delta_sigma_C at N_C = 2e6 cycles
(§1.3.3.2); the categories of Tables 8.1-8.10 are :data:`DETAIL_CATEGORIES_MPA`.

* N_R = 2e6 (Delta_sigma_C / Delta_sigma)^3 down to the constant amplitude
  fatigue limit Delta_sigma_D = (2/5)^(1/3) Delta_sigma_C (= 0.737 Delta_sigma_C)
  at N_D = 5e6;
* N_R = 5e6 (Delta_sigma_D / Delta_sigma)^5 down to the cut-off limit
  Delta_sigma_L = (5/100)^(1/5) Delta_sigma_D (= 0.549 Delta_sigma_D) at N_L = 1e8;
* no damage below the cut-off (N_R = inf).

The exact ratios (2/5)^(1/3) and (5/100)^(1/5) are used, not the rounded 0.737
and 0.549, so the two branches meet exactly at N_D and N_L.

Partial factors. The load effect is multiplied by gamma_Ff and the strength
divided by gamma_Mf (EN 1993-1-9 §8, Eq. (8.2), and Annex A): a range Delta_sigma
has the endurance of the curve at gamma_Ff Delta_sigma with all of
Delta_sigma_C, Delta_sigma_D and Delta_sigma_L divided by gamma_Mf. gamma_Ff
defaults to 1.0 (the value recommended for bridges, EN 1993-2 §9.3),
gamma_Mf to 1.35: EN 1993-1-9 §3, Table 3.1 recommends
:data:`GAMMA_MF_TABLE_3_1` (safe life, high consequence 1.35; safe life, low
consequence 1.15; damage tolerant, high consequence 1.15; damage tolerant, low
consequence 1.00); the National Annex may set others. :func:`gamma_mf` looks
the table up.

Miner's rule (EN 1993-1-9 Annex A): D = sum_i n_i / N_R(Delta_sigma_i) over
the counted cycles (n_i = 0.5 or 1.0); the detail fails at D = 1, so 1 / D
identical crossings exhaust it. Counting each crossing's residue as half
cycles is the ASTM convention. It is exact for a train of identical crossings
whose residue is symmetric (0 -> peak -> 0: two half cycles of one range make
the full cycle); in general the residues of consecutive crossings pair into
full cycles that span crossings, which can give somewhat more damage per
crossing than ``damage_per_crossing`` (count the repeated history to see it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.validate import choice, history, number

#: Detail categories (Delta_sigma_C in MPa) of EN 1993-1-9:2005 Tables 8.1-8.10 and Fig. 7.1.
DETAIL_CATEGORIES_MPA = (160, 140, 125, 112, 100, 90, 80, 71, 63, 56, 50, 45, 40, 36)
N_C = 2e6  # cycles at the reference fatigue strength Delta_sigma_C
N_D = 5e6  # cycles at the constant amplitude fatigue limit Delta_sigma_D
N_L = 1e8  # cycles at the cut-off limit Delta_sigma_L
M1 = 3.0  # slope above Delta_sigma_D
M2 = 5.0  # slope between Delta_sigma_L and Delta_sigma_D
RATIO_D_C = (N_C / N_D) ** (1.0 / M1)  # (2/5)^(1/3) = 0.7368
RATIO_L_D = (N_D / N_L) ** (1.0 / M2)  # (5/100)^(1/5) = 0.5493

#: EN 1993-1-9:2005 Table 3.1, recommended gamma_Mf by (assessment method, consequence of failure).
GAMMA_MF_TABLE_3_1 = {
    ("damage tolerant", "low"): 1.00,
    ("damage tolerant", "high"): 1.15,
    ("safe life", "low"): 1.15,
    ("safe life", "high"): 1.35,
}
ASSESSMENT_METHODS = ("damage tolerant", "safe life")
CONSEQUENCES = ("low", "high")
DEFAULT_GAMMA_FF = 1.0
DEFAULT_GAMMA_MF = GAMMA_MF_TABLE_3_1[("safe life", "high")]
DEFAULT_BIN_WIDTH_MPA = 1.0
MAX_BINS = 100_000
_MPA = 1e6


def gamma_mf(assessment: str = "safe life", consequence: str = "high") -> float:
    """gamma_Mf of EN 1993-1-9:2005 Table 3.1 (recommended values; the National Annex may differ).

    ``assessment`` is ``"safe life"`` or ``"damage tolerant"``, ``consequence``
    ``"high"`` or ``"low"``: 1.35, 1.15, 1.15, 1.00.
    """
    a = choice("assessment", assessment, ASSESSMENT_METHODS, fold_case=True)
    c = choice("consequence", consequence, CONSEQUENCES, fold_case=True)
    return GAMMA_MF_TABLE_3_1[(a, c)]


@dataclass(frozen=True)
class DetailCategory:
    """An EN 1993-1-9 detail category: the S-N curve of Fig. 7.1 through Delta_sigma_C at 2e6 cycles.

    ``delta_sigma_c_mpa`` must be one of :data:`DETAIL_CATEGORIES_MPA` (36 to
    160 MPa). The curve's limits, in Pa, are the properties
    ``delta_sigma_c_pa``, ``delta_sigma_d_pa`` (constant amplitude fatigue
    limit, 0.737 Delta_sigma_C at 5e6) and ``delta_sigma_l_pa`` (cut-off,
    0.549 Delta_sigma_D at 1e8); none includes gamma_Mf.
    """

    delta_sigma_c_mpa: float

    def __post_init__(self):
        value = self.delta_sigma_c_mpa
        ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
        if ok:
            ok = math.isfinite(float(value)) and float(value) in DETAIL_CATEGORIES_MPA
        if not ok:
            raise InputError(
                f"delta_sigma_c_mpa = {value!r}: the detail category must be one of EN 1993-1-9's "
                f"{', '.join(map(str, DETAIL_CATEGORIES_MPA))} (MPa, the fatigue strength at 2e6 "
                "cycles)"
            )
        object.__setattr__(self, "delta_sigma_c_mpa", float(value))

    @property
    def delta_sigma_c_pa(self) -> float:
        return self.delta_sigma_c_mpa * _MPA

    @property
    def delta_sigma_d_pa(self) -> float:
        return RATIO_D_C * self.delta_sigma_c_pa

    @property
    def delta_sigma_l_pa(self) -> float:
        return RATIO_L_D * self.delta_sigma_d_pa


@dataclass(frozen=True, eq=False)
class Cycles:
    """Rainflow-counted cycles: range (Pa, >= 0), mean (Pa) and count (1.0 full, 0.5 half) each.

    The arrays are 1-D, of equal length, read-only, in the order the count
    closed them (closed cycles as they close, then the residue's half cycles).
    """

    ranges_pa: np.ndarray
    means_pa: np.ndarray
    counts: np.ndarray

    def __post_init__(self):
        arrays = {}
        for name in ("ranges_pa", "means_pa", "counts"):
            value = getattr(self, name)
            try:
                a = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{name} = {value!r}: must be a 1-D array of numbers") from None
            if a.ndim != 1:
                raise InputError(f"{name}: shape {a.shape}; must be 1-D")
            if not np.all(np.isfinite(a)):
                i = int(np.flatnonzero(~np.isfinite(a))[0])
                raise InputError(f"{name}[{i}] = {float(a[i])!r}: all values must be finite")
            arrays[name] = a
        n = arrays["ranges_pa"].size
        for name, a in arrays.items():
            if a.size != n:
                raise InputError(
                    f"{name}: {a.size} values; ranges_pa, means_pa and counts must have equal lengths "
                    f"(ranges_pa has {n})"
                )
        bad = np.flatnonzero(arrays["ranges_pa"] < 0.0)
        if bad.size:
            raise InputError(
                f"ranges_pa[{bad[0]}] = {float(arrays['ranges_pa'][bad[0]])!r}: stress ranges must be >= 0 Pa"
            )
        bad = np.flatnonzero(arrays["counts"] <= 0.0)
        if bad.size:
            raise InputError(
                f"counts[{bad[0]}] = {float(arrays['counts'][bad[0]])!r}: cycle counts must be > 0 "
                "(0.5 for a half cycle, 1.0 for a full one)"
            )
        for name, a in arrays.items():
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @property
    def total(self) -> float:
        """Number of cycles (half cycles count 0.5)."""
        return float(self.counts.sum())


@dataclass(frozen=True, eq=False)
class FatigueReport:
    """Fatigue of one crossing's stress history at one detail (see :func:`fatigue_report`).

    ``bin_edges_mpa`` (nbins + 1) are the stress-range histogram's edges in
    MPa, from 0 in steps of the bin width; ``bin_counts`` the cycles in each
    bin (half cycles count 0.5; a range on an edge goes to the upper bin, the
    last bin is closed) and ``bin_damage`` their Miner damage.
    ``damage_per_crossing`` is D, ``crossings_to_failure`` 1 / D (inf when no
    range reaches the cut-off), ``max_range_pa`` the largest counted range
    (0 when none).
    """

    category: DetailCategory
    gamma_ff: float
    gamma_mf: float
    cycles: Cycles
    bin_edges_mpa: np.ndarray
    bin_counts: np.ndarray
    bin_damage: np.ndarray
    damage_per_crossing: float
    crossings_to_failure: float
    max_range_pa: float


def rainflow_cycles(stress_pa) -> Cycles:
    """Rainflow count (ASTM E1049-85 §5.4.4) of a stress history ``stress_pa`` (Pa, 1-D, >= 2 samples).

    Uses ``rainflow.extract_cycles``; raises ``ModuleNotFoundError`` naming the
    package when ``rainflow`` is not installed.
    """
    try:
        import rainflow
    except ImportError as exc:
        raise ModuleNotFoundError(
            "rainflow_cycles needs the 'rainflow' package (ASTM E1049-85 rainflow counting): "
            "pip install 'rainflow>=3.2'",
            name="rainflow",
        ) from exc
    stress = history("stress_pa", stress_pa)
    rows = [(rng, mean, count) for rng, mean, count, _, _ in rainflow.extract_cycles(stress) if rng > 0.0]
    if not rows:
        return Cycles(np.empty(0), np.empty(0), np.empty(0))
    ranges, means, counts = (np.array(c, dtype=float) for c in zip(*rows))
    return Cycles(ranges, means, counts)


def endurance_cycles(range_pa, category, *, gamma_ff: float = DEFAULT_GAMMA_FF, gamma_mf: float = DEFAULT_GAMMA_MF):
    """Endurance N_R of a stress range (EN 1993-1-9:2005 §7.1, Fig. 7.1), with partial factors.

    ``range_pa`` is a range >= 0 in Pa or an array of them; ``category`` a
    :class:`DetailCategory` or its Delta_sigma_C in MPa. With s = gamma_ff x
    range and C, D, L = Delta_sigma_C, Delta_sigma_D, Delta_sigma_L divided by
    gamma_mf: N = 2e6 (C/s)^3 for s >= D, 5e6 (D/s)^5 for L <= s < D, inf for
    s < L. Returns a float for a scalar ``range_pa``, an array otherwise.
    """
    category = _category(category)
    gff, gmf = _factors(gamma_ff, gamma_mf)
    scalar = np.ndim(range_pa) == 0
    try:
        ranges = np.array(range_pa, dtype=float, ndmin=1)
    except (TypeError, ValueError):
        raise InputError(f"range_pa = {range_pa!r}: must be a stress range in Pa or an array of them") from None
    bad = np.flatnonzero(~(np.isfinite(ranges) & (ranges >= 0.0)))
    if bad.size:
        raise InputError(
            f"range_pa[{bad[0]}] = {float(ranges.flat[bad[0]])!r}: stress ranges must be finite and >= 0 Pa"
        )
    n = _endurance(ranges, category, gff, gmf)
    return float(n[0]) if scalar else n.reshape(np.shape(range_pa))


def miner_damage(
    cycles: Cycles, category, *, gamma_ff: float = DEFAULT_GAMMA_FF, gamma_mf: float = DEFAULT_GAMMA_MF
) -> float:
    """Palmgren-Miner damage D = sum n_i / N_R(Delta_sigma_i) of counted ``cycles`` (EN 1993-1-9 Annex A).

    ``cycles`` is a :class:`Cycles` (from :func:`rainflow_cycles`); the other
    arguments are those of :func:`endurance_cycles`. Ranges below the cut-off
    add nothing.
    """
    if not isinstance(cycles, Cycles):
        raise InputError(
            f"cycles = {type(cycles).__name__} object: must be a Cycles record "
            "(rainflow_cycles(stress_pa) counts a stress history)"
        )
    category = _category(category)
    gff, gmf = _factors(gamma_ff, gamma_mf)
    return float(np.sum(cycles.counts / _endurance(cycles.ranges_pa, category, gff, gmf)))


def fatigue_report(
    stress_pa,
    category,
    *,
    gamma_ff: float = DEFAULT_GAMMA_FF,
    gamma_mf: float = DEFAULT_GAMMA_MF,
    bin_width_mpa: float = DEFAULT_BIN_WIDTH_MPA,
) -> FatigueReport:
    """Rainflow spectrum, Miner damage per crossing and crossings to failure of one crossing's ``stress_pa``.

    ``stress_pa`` is the stress history (Pa) at the detail during one crossing;
    ``category``, ``gamma_ff`` and ``gamma_mf`` are those of
    :func:`endurance_cycles`; ``bin_width_mpa`` (> 0, default 1 MPa) the width
    of the range histogram's bins.
    """
    category = _category(category)
    gff, gmf = _factors(gamma_ff, gamma_mf)
    width = number("bin_width_mpa", bin_width_mpa, minimum=0.0, strict=True, unit="MPa")
    cycles = rainflow_cycles(stress_pa)
    max_range = float(cycles.ranges_pa.max()) if cycles.ranges_pa.size else 0.0
    nbins = max(1, math.ceil(max_range / _MPA / width))
    if nbins > MAX_BINS:
        raise InputError(
            f"bin_width_mpa = {bin_width_mpa!r}: the largest range, {max_range / _MPA:.6g} MPa, needs "
            f"{nbins} bins; at most {MAX_BINS} are made (use wider bins, and check that stress_pa is in "
            "Pa)"
        )
    edges = np.arange(nbins + 1) * width
    ranges_mpa = cycles.ranges_pa / _MPA
    damage = cycles.counts / _endurance(cycles.ranges_pa, category, gff, gmf)
    bin_counts, _ = np.histogram(ranges_mpa, bins=edges, weights=cycles.counts)
    bin_damage, _ = np.histogram(ranges_mpa, bins=edges, weights=damage)
    total = float(damage.sum())
    return FatigueReport(
        category=category,
        gamma_ff=gff,
        gamma_mf=gmf,
        cycles=cycles,
        bin_edges_mpa=edges,
        bin_counts=bin_counts,
        bin_damage=bin_damage,
        damage_per_crossing=total,
        crossings_to_failure=1.0 / total if total > 0.0 else math.inf,
        max_range_pa=max_range,
    )


def _endurance(ranges_pa: np.ndarray, category: DetailCategory, gamma_ff: float, gamma_mf: float) -> np.ndarray:
    s = gamma_ff * np.asarray(ranges_pa, dtype=float)
    c = category.delta_sigma_c_pa / gamma_mf
    d = category.delta_sigma_d_pa / gamma_mf
    lo = category.delta_sigma_l_pa / gamma_mf
    n = np.full(s.shape, math.inf)
    upper = s >= d
    middle = (s >= lo) & ~upper
    n[upper] = N_C * (c / s[upper]) ** M1
    n[middle] = N_D * (d / s[middle]) ** M2
    return n


def _category(category) -> DetailCategory:
    return category if isinstance(category, DetailCategory) else DetailCategory(category)


def _factors(gamma_ff, gamma_mf) -> tuple[float, float]:
    return (number("gamma_ff", gamma_ff, minimum=1.0), number("gamma_mf", gamma_mf, minimum=1.0))
