"""Bridge response post-processing (paper §3.3 and §4.5): impact factors and design codes;
fatigue (EN 1993-1-9) and ride comfort (ISO 2631-1).

>>> from tivbi.response import impact_factor, design_code_table
>>> r = impact_factor(result, method="highpass", cutoff_hz=2.0)   # or "auto"; "definition", "jtg-j21"
>>> r.value, r.cutoff_hz, r.highpass_m, r.lowpass_m               # mu and the signals used (Fig. 11)
>>> design_code_table(span_m=30.0, frequency_hz=4.84, axles=2)    # [(code, clause, mu), ...] (Fig. 17)
>>> fatigue_report(stress_pa, DetailCategory(71)).crossings_to_failure  # rainflow + Miner, EN 1993-1-9
>>> comfort_report(a_m_s2, dt_s, "Wk").rms_m_s2                    # ISO 2631-1 weighted r.m.s., VDV, MTVV

``result`` is any object with ``t`` (s), ``midspan_deflection_m`` and
``static_midspan_deflection_m`` (m, downward positive); plain arrays go to
:func:`impact_factor_from_signals`.
"""

from tivbi.response.codes import (
    CodeRow,
    aashto_lrfd_2012,
    aashto_standard,
    design_code_table,
    din_1072,
    en_1991_2_as_quoted,
    japan_jra,
    jtg_d60_2015,
    ohbdc_1991,
)
from tivbi.response.comfort import (
    COMFORT_REACTIONS,
    WEIGHTING_PARAMETERS,
    WEIGHTINGS,
    ComfortReport,
    comfort_reactions,
    comfort_report,
    crest_factor,
    mtvv,
    running_rms,
    vdv,
    weighted_acceleration,
    weighted_rms,
    weighting_response,
    weighting_sos,
)
from tivbi.response.fatigue import (
    DETAIL_CATEGORIES_MPA,
    GAMMA_MF_TABLE_3_1,
    Cycles,
    DetailCategory,
    FatigueReport,
    endurance_cycles,
    fatigue_report,
    gamma_mf,
    miner_damage,
    rainflow_cycles,
)
from tivbi.response.impact import (
    METHODS,
    ImpactFactor,
    auto_cutoff_hz,
    impact_factor,
    impact_factor_from_signals,
    zero_phase_highpass,
)

__all__ = [
    "COMFORT_REACTIONS",
    "DETAIL_CATEGORIES_MPA",
    "GAMMA_MF_TABLE_3_1",
    "METHODS",
    "WEIGHTINGS",
    "WEIGHTING_PARAMETERS",
    "CodeRow",
    "ComfortReport",
    "Cycles",
    "DetailCategory",
    "FatigueReport",
    "ImpactFactor",
    "aashto_lrfd_2012",
    "aashto_standard",
    "auto_cutoff_hz",
    "comfort_reactions",
    "comfort_report",
    "crest_factor",
    "design_code_table",
    "din_1072",
    "en_1991_2_as_quoted",
    "endurance_cycles",
    "fatigue_report",
    "gamma_mf",
    "impact_factor",
    "impact_factor_from_signals",
    "japan_jra",
    "jtg_d60_2015",
    "miner_damage",
    "mtvv",
    "ohbdc_1991",
    "rainflow_cycles",
    "running_rms",
    "vdv",
    "weighted_acceleration",
    "weighted_rms",
    "weighting_response",
    "weighting_sos",
    "zero_phase_highpass",
]
