"""Vertical datums: S-57 ``VERDAT`` codes (DSPM ``SDAT`` / ``VDAT``) and the abbreviations tide stations use."""

from __future__ import annotations

#: S-57 attribute VERDAT (IHO S-57 Appendix A): code -> (abbreviation a station's datums use, meaning).
VERDAT: dict[int, tuple[str, str]] = {
    1: ("MLWS", "mean low water springs"),
    2: ("MLLWS", "mean lower low water springs"),
    3: ("MSL", "mean sea level"),
    4: ("LLW", "lowest low water"),
    5: ("MLW", "mean low water"),
    6: ("LLWS", "lowest low water springs"),
    7: ("AMLWS", "approximate mean low water springs"),
    8: ("ISLW", "Indian spring low water"),
    9: ("LWS", "low water springs"),
    10: ("ALAT", "approximate lowest astronomical tide"),
    11: ("NLLW", "nearly lowest low water"),
    12: ("MLLW", "mean lower low water"),
    13: ("LW", "low water"),
    14: ("AMLW", "approximate mean low water"),
    15: ("AMLLW", "approximate mean lower low water"),
    16: ("MHW", "mean high water"),
    17: ("MHWS", "mean high water springs"),
    18: ("HW", "high water"),
    19: ("AMSL", "approximate mean sea level"),
    20: ("HWS", "high water springs"),
    21: ("MHHW", "mean higher high water"),
    22: ("ESLW", "equinoctial spring low water"),
    23: ("LAT", "lowest astronomical tide"),
    24: ("LOCAL", "local datum"),
    25: ("IGLD1985", "International Great Lakes Datum 1985"),
    26: ("MWL", "mean water level"),
    27: ("LLWLT", "lower low water large tide"),
    28: ("HHWLT", "higher high water large tide"),
    29: ("NHHW", "nearly highest high water"),
    30: ("HAT", "highest astronomical tide"),
}


def datum_name(code: int) -> str:
    """The abbreviation of a VERDAT code (``MLLW`` for 12), or ``VERDAT <code>`` for one not listed."""
    return VERDAT[code][0] if code in VERDAT else f"VERDAT {code}"


def datum_label(code: int) -> str:
    """``MLLW (mean lower low water)``: for messages."""
    return f"{VERDAT[code][0]} ({VERDAT[code][1]})" if code in VERDAT else f"VERDAT {code} (not an S-57 datum code)"
