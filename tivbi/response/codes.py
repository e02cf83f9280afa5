"""Design-code impact factors (dynamic load allowances) compared in the paper (§4.5, Fig. 17).

Each function takes only what its code uses (span, first vertical bending
frequency, axle count, component) and returns the impact factor mu, the
fraction added to the static live-load effect. :func:`design_code_table`
evaluates them all for one bridge. Formulas and clause numbers are those the
paper and the review literature cite for the editions named (not checked
against the standards' own texts); the paper's own values for its 30 m,
4.84 Hz bridge are quoted in each docstring.
"""

from __future__ import annotations

import math
import numbers
from typing import NamedTuple

from tivbi import validate
from tivbi.errors import InputError

FEET_PER_M = 1.0 / 0.3048

JRA_BRIDGE_TYPES = ("steel", "rc", "pc")
JRA_LOADS = ("T", "L")
AASHTO_LRFD_CASES = {
    "deck-joints": 0.75,  # deck joints, all limit states
    "fatigue": 0.15,  # all other components, fatigue and fracture limit state
    "other": 0.33,  # all other components, all other limit states
}
EN_1991_2_AS_QUOTED = {"shear": 0.2, "moment": 0.4}

PAPER_SPAN_M = 30.0
PAPER_FREQUENCY_HZ = 4.84
PAPER_AXLES = 2
#: relative tolerance on the span within which the paper's EN 1991-2 reading (30 m) is shown
EN_SPAN_REL_TOL = 0.01


class CodeRow(NamedTuple):
    """One line of the comparison: code (and case), clause, impact factor mu."""

    code: str
    clause: str
    value: float


def jtg_d60_2015(frequency_hz: float) -> float:
    """China, JTG D60-2015 *General Specifications for Design of Highway Bridges and Culverts*, 4.3.2.

    Vehicle impact coefficient from the structure's fundamental frequency f (Hz):
    mu = 0.05 for f < 1.5; mu = 0.1767 ln f - 0.0157 for 1.5 <= f <= 14;
    mu = 0.45 for f > 14. The formula is not continuous at the range ends
    (0.0559 at 1.5 Hz, 0.4506 at 14 Hz); the code's values are kept.
    Paper: 0.26 for its bridge (f = 4.84 Hz gives 0.2629).
    """
    f = _positive(frequency_hz, "frequency_hz", "Hz")
    if f < 1.5:
        return 0.05
    if f > 14.0:
        return 0.45
    return 0.1767 * math.log(f) - 0.0157


def japan_jra(span_m: float, bridge_type: str = "steel", load: str = "T") -> float:
    """Japan, JRA *Specifications for Highway Bridges*, Part I (Common), 2.2.3 Impact (2002 edition).

    Impact coefficient i from the span L (m): steel bridges i = 20/(50 + L);
    reinforced-concrete bridges 20/(50 + L) for the T load and 7/(20 + L) for
    the L load; prestressed-concrete bridges 20/(50 + L) (T load) and
    10/(25 + L) (L load). The paper uses 20/(50 + L): 0.25 at L = 30 m.
    """
    span = _positive(span_m, "span_m", "m")
    if bridge_type not in JRA_BRIDGE_TYPES:
        raise InputError(f"bridge_type = {bridge_type!r}: must be one of {', '.join(JRA_BRIDGE_TYPES)}")
    if load not in JRA_LOADS:
        raise InputError(f"load = {load!r}: must be one of {', '.join(JRA_LOADS)} (T: vehicle load, L: lane load)")
    if bridge_type == "steel" or load == "T":
        return 20.0 / (50.0 + span)
    if bridge_type == "rc":
        return 7.0 / (20.0 + span)
    return 10.0 / (25.0 + span)


def aashto_lrfd_2012(case: str = "other") -> float:
    """USA, AASHTO LRFD Bridge Design Specifications (6th ed., 2012), 3.6.2.1, Table 3.6.2.1-1.

    Dynamic load allowance IM, applied to the design truck or tandem (not the
    lane load): ``"deck-joints"`` 0.75 (deck joints, all limit states),
    ``"fatigue"`` 0.15 (all other components, fatigue and fracture),
    ``"other"`` 0.33 (all other components, all other limit states).
    Independent of span and frequency. Paper: close to 0.3 (0.33).
    """
    if case not in AASHTO_LRFD_CASES:
        raise InputError(f"case = {case!r}: must be one of {', '.join(AASHTO_LRFD_CASES)}")
    return AASHTO_LRFD_CASES[case]


def aashto_standard(span_m: float) -> float:
    """USA, AASHTO *Standard Specifications for Highway Bridges* (17th ed., 2002), 3.8.2.1, Eq. (3-1).

    Impact fraction I = 50 / (L + 125) <= 0.30, with L the loaded span in feet
    (L_ft = span_m / 0.3048). 30 m = 98.43 ft gives 0.2238.
    """
    span_ft = _positive(span_m, "span_m", "m") * FEET_PER_M
    return min(50.0 / (span_ft + 125.0), 0.30)


def ohbdc_1991(axles: int) -> float:
    """Canada, *Ontario Highway Bridge Design Code* (OHBDC, 3rd ed., 1991), Section 2, dynamic load allowance.

    By the number of axles of the design truck that produce the load effect:
    0.40 for one axle, 0.30 for two axles, 0.25 for three or more. (The 1983
    edition used a frequency-dependent curve instead.) The paper's two-axle
    truck gives 0.30 (paper: close to 0.3).
    """
    if isinstance(axles, bool) or not isinstance(axles, numbers.Integral) or axles < 1:
        raise InputError(f"axles = {axles!r}: must be a whole number of axles >= 1")
    if axles == 1:
        return 0.40
    if axles == 2:
        return 0.30
    return 0.25


def din_1072(span_m: float) -> float:
    """Germany, DIN 1072:1985-12 *Strassen- und Wegbruecken; Lastannahmen*, 3.3.4 Schwingbeiwert.

    Dynamic factor phi = 1.4 - 0.008 L_phi >= 1.0 with L_phi the governing
    span in m, i.e. mu = phi - 1 = max(0.4 - 0.008 L, 0): 0.16 at 30 m (zero
    from 50 m). The paper does not print its German value; it only says the
    US, Canadian and German values "tend to be close to 0.3", which 0.16 is not.
    """
    span = _positive(span_m, "span_m", "m")
    return max(1.4 - 0.008 * span, 1.0) - 1.0


def en_1991_2_as_quoted(effect: str) -> float:
    """Europe, EN 1991-2:2003 (CEN), as the paper quotes it: 0.2 for shear, 0.4 for bending moment.

    EN 1991-2 itself has no separate impact factor for road bridges: the
    characteristic values of its load models (LM1 in 4.3.2, LM2 in 4.3.3)
    already include the dynamic amplification; only near expansion joints
    does it add a factor, Delta phi_fat = 1.30 (1 - D/26) >= 1 for fatigue
    (4.6.1(6), D the distance to the joint in m). The 0.2 (shear) and 0.4
    (moment) are the paper's reading for its bridge (probably the span-
    dependent amplification behind the LM1 calibration), reproduced here as
    quoted, not computed from the code.
    """
    if effect not in EN_1991_2_AS_QUOTED:
        raise InputError(f"effect = {effect!r}: must be one of {', '.join(EN_1991_2_AS_QUOTED)}")
    return EN_1991_2_AS_QUOTED[effect]


def design_code_table(
    span_m: float = PAPER_SPAN_M, frequency_hz: float = PAPER_FREQUENCY_HZ, axles: int = PAPER_AXLES
) -> list[CodeRow]:
    """Every code's impact factor for a bridge of span ``span_m`` (m), first vertical bending
    frequency ``frequency_hz`` (Hz) and a vehicle with ``axles`` axles, in the order of the
    paper's Fig. 17 discussion. The EN 1991-2 rows are the paper's reading for its 30 m
    bridge, not computed (:func:`en_1991_2_as_quoted`): they are included only for a
    span of 30 m (within :data:`EN_SPAN_REL_TOL`), never claimed for another bridge."""
    rows = [
        CodeRow("JTG D60-2015 (China)", "4.3.2", jtg_d60_2015(frequency_hz)),
        CodeRow("JRA SHB (Japan), steel", "Part I 2.2.3", japan_jra(span_m)),
        CodeRow("AASHTO LRFD 2012 (USA)", "Table 3.6.2.1-1", aashto_lrfd_2012("other")),
        CodeRow("AASHTO LRFD 2012, fatigue", "Table 3.6.2.1-1", aashto_lrfd_2012("fatigue")),
        CodeRow("AASHTO Standard 2002 (USA)", "3.8.2.1", aashto_standard(span_m)),
        CodeRow("OHBDC 1991 (Canada)", "Sec. 2 (DLA)", ohbdc_1991(axles)),
        CodeRow("DIN 1072:1985 (Germany)", "3.3.4", din_1072(span_m)),
    ]
    if math.isclose(_positive(span_m, "span_m", "m"), PAPER_SPAN_M, rel_tol=EN_SPAN_REL_TOL):
        rows += [
            CodeRow("EN 1991-2, shear (paper, 30 m)", "4.3 (in LM1)", en_1991_2_as_quoted("shear")),
            CodeRow("EN 1991-2, moment (paper, 30 m)", "4.3 (in LM1)", en_1991_2_as_quoted("moment")),
        ]
    return rows


def add_cli_arguments(parser) -> None:
    """Arguments of ``tivbi codes`` (defaults: the paper's bridge and truck)."""
    parser.add_argument(
        "--span-m", default=str(PAPER_SPAN_M), help=f"span length, m (default {PAPER_SPAN_M:g}, the paper's bridge)"
    )
    parser.add_argument(
        "--frequency-hz",
        default=str(PAPER_FREQUENCY_HZ),
        help=f"first vertical bending frequency, Hz (default {PAPER_FREQUENCY_HZ:g})",
    )
    parser.add_argument(
        "--axles",
        default=str(PAPER_AXLES),
        help=f"axles of the design vehicle (default {PAPER_AXLES}, the paper's truck)",
    )


def run_cli(args) -> int:
    """``tivbi codes``: print every code's impact factor for one bridge."""

    span = _cli_number(args.span_m, "--span-m", "a span length in m, > 0")
    frequency = _cli_number(args.frequency_hz, "--frequency-hz", "a frequency in Hz, > 0")
    try:
        axles = int(args.axles)
    except ValueError:
        axles = 0
    if axles < 1 or str(axles) != args.axles.strip():
        raise InputError(f"--axles = {args.axles!r}: must be a whole number of axles >= 1")
    rows = design_code_table(span, frequency, axles)
    print(
        f"Design-code impact factors: span {span:g} m ({span * FEET_PER_M:.1f} ft), "
        f"first frequency {frequency:g} Hz, {axles} axle{'s' if axles > 1 else ''}"
    )
    width_code = max(len(r.code) for r in rows)
    width_clause = max(len(r.clause) for r in rows)
    print(f"  {'code':<{width_code}}  {'clause':<{width_clause}}  mu")
    for r in rows:
        print(f"  {r.code:<{width_code}}  {r.clause:<{width_clause}}  {r.value:.3f}")
    if not any(r.code.startswith("EN 1991-2") for r in rows):
        print("  (EN 1991-2: the paper's 0.2 shear / 0.4 moment are its reading for a 30 m span; not shown)")
    return 0


def _cli_number(text: str, option: str, accepted: str) -> float:

    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and x > 0.0):
        raise InputError(f"{option} = {text!r}: must be {accepted}")
    return x


def _positive(value, name: str, unit: str) -> float:
    return validate.number(name, value, minimum=0.0, strict=True, unit=unit)
