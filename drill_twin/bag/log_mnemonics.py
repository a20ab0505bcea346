"""Well-log (LAS, DLIS) curve mnemonics of rig sensors -> the twin's measured quantities, and the unit
spellings of logging systems -> pint.

Mnemonics are the ones rig-site data systems and service companies write (WITS/WITSML-style surface
data: HKLA, TQA, RPMA, SWOB, BPOS, SPPA, ...); they are matched case-insensitively and without a
lasio duplicate suffix (`HKLD:1`). Earlier entries of a quantity win when a log carries several curves
of it (e.g. both SWOB and DWOB): the others are left out with a note, and `--map` picks another one.
"""
from __future__ import annotations

import re

# mnemonic -> quantity name (drill_twin.bag.topics.QUANTITIES); order within a quantity = preference
MNEMONICS: dict[str, str] = {
    # hookload
    "HKLA": "hookload", "HKLD": "hookload", "HKL": "hookload", "HKLX": "hookload", "HKLDAV": "hookload",
    "HOOKLOAD": "hookload", "HKLDA": "hookload",
    # surface (top-drive / rotary) torque
    "TQA": "surface_torque", "STOR": "surface_torque", "TORQ": "surface_torque", "TQX": "surface_torque",
    "TDTQ": "surface_torque", "RTQ": "surface_torque", "TORQUE": "surface_torque", "SRFTQ": "surface_torque",
    # surface rotary speed
    "RPMA": "top_drive_rpm", "RPM": "top_drive_rpm", "SRPM": "top_drive_rpm", "TDRPM": "top_drive_rpm",
    "RPMX": "top_drive_rpm", "TDS": "top_drive_rpm", "ROTSPD": "top_drive_rpm",
    # downhole rotary speed
    "RPMB": "bit_rpm", "BRPM": "bit_rpm", "DRPM": "bit_rpm", "DHRPM": "bit_rpm", "RPMM": "bit_rpm",
    # weight on bit (surface estimate first, downhole measurement second)
    "SWOB": "wob", "WOBA": "wob", "WOB": "wob", "WOBX": "wob", "DWOB": "wob",
    # torque on bit (downhole)
    "TOB": "bit_torque", "DTOR": "bit_torque", "DHTQ": "bit_torque", "BTOR": "bit_torque", "DTOB": "bit_torque",
    # depths
    "DBTM": "bit_depth", "BDEP": "bit_depth", "BITDEP": "bit_depth", "DBIT": "bit_depth",
    "DMEA": "hole_depth", "HDEP": "hole_depth", "HOLEDEP": "hole_depth", "DHOL": "hole_depth",
    # block
    "BPOS": "block_position", "BLKPOS": "block_position", "BHT": "block_position", "BLKH": "block_position",
    "BVEL": "hook_velocity", "BLKVEL": "hook_velocity",
    # standpipe pressure
    "SPPA": "standpipe_pressure", "SPP": "standpipe_pressure", "SPPX": "standpipe_pressure",
    "STPR": "standpipe_pressure", "PRES": "standpipe_pressure",
    # rate of penetration
    "ROPA": "rop", "ROP": "rop", "ROPI": "rop", "ROP5": "rop",
    # top-drive motor
    "TDCUR": "motor_current", "TDA": "motor_current", "TDAMP": "motor_current",
    "TDVOLT": "motor_voltage", "TDV": "motor_voltage",
}

# Index mnemonics that say the log is depth-indexed (LAS 2.0: DEPT/DEPTH; DLIS index channels)
DEPTH_INDEX = {"DEPT", "DEPTH", "MD", "TDEP", "DEP", "TVD", "BDEP", "DMEA", "DBTM"}
TIME_INDEX = {"TIME", "ETIM", "ETIME", "TIM", "TIMESTAMP", "DATETIME", "ELAPSED", "TIME_S", "INDEX_TIME"}

# Unit spellings of logging systems (LAS/DLIS are mostly upper case; pint reads `S` as siemens, `T` as
# tesla, `KN.M` not at all). Matched case-insensitively after whitespace is removed; others go to pint.
LOG_UNITS: dict[str, str] = {
    "S": "s", "SEC": "s", "SECS": "s", "MS": "ms", "MSEC": "ms", "US": "us", "0.1MS": "100*us",
    "MIN": "min", "H": "hour", "HR": "hour", "HRS": "hour", "HOUR": "hour", "D": "day", "DAY": "day",
    "N": "N", "KN": "kN", "MN": "MN", "DAN": "daN", "KDAN": "1000*daN", "LBF": "lbf", "KLBF": "klbf",
    "KLB": "klbf", "KIPS": "kip", "KIP": "kip", "KGF": "kgf", "TF": "tf", "TON": "tf", "T": "tf", "TONF": "tf",
    "1000LBF": "klbf",
    "N.M": "N*m", "NM": "N*m", "N-M": "N*m", "KN.M": "kN*m", "KNM": "kN*m", "KN-M": "kN*m",
    "FT.LBF": "ft*lbf", "FTLBF": "ft*lbf", "FT-LBF": "ft*lbf", "LBF.FT": "ft*lbf", "FTLB": "ft*lbf",
    "KFT.LBF": "kft_lbf", "KFTLBF": "kft_lbf", "KFT-LBF": "kft_lbf", "KFTLB": "kft_lbf", "KLBF.FT": "kft_lbf",
    "1000FT.LBF": "kft_lbf", "DAN.M": "daN*m", "KDAN.M": "1000*daN*m",
    "RPM": "rpm", "REV/MIN": "rpm", "C/MIN": "rpm", "1/MIN": "rpm", "R/MIN": "rpm", "RAD/S": "rad/s",
    "M": "m", "FT": "ft", "F": "ft", "IN": "inch", "CM": "cm", "MM": "mm", "KM": "km",
    "M/S": "m/s", "FT/S": "ft/s", "M/H": "m/hour", "M/HR": "m/hour", "FT/H": "ft/hour", "FT/HR": "ft/hour",
    "FT/MIN": "ft/min", "M/MIN": "m/min", "MM/S": "mm/s",
    "PA": "Pa", "KPA": "kPa", "MPA": "MPa", "BAR": "bar", "PSI": "psi", "KPSI": "kpsi", "PSIG": "psi",
    "A": "A", "AMP": "A", "AMPS": "A", "V": "V", "VOLT": "V", "KV": "kV",
}

_LAS_DUPLICATE = re.compile(r":\d+$")


def normalise_mnemonic(mnemonic: str) -> str:
    """`hkla ` / `HKLA:1` (lasio's duplicate suffix) -> `HKLA`."""
    return _LAS_DUPLICATE.sub("", mnemonic.strip()).upper()


def quantity_for_mnemonic(mnemonic: str) -> str | None:
    """The quantity a curve mnemonic measures, or None."""
    return MNEMONICS.get(normalise_mnemonic(mnemonic))


def pint_unit(text: str) -> str:
    """A log's unit text in pint syntax (`KLBF` -> `klbf`, `KN.M` -> `kN*m`, `S` -> `s`); others as given."""
    key = re.sub(r"\s+", "", text).upper()
    return LOG_UNITS.get(key, text.strip())


__all__ = ["MNEMONICS", "LOG_UNITS", "DEPTH_INDEX", "TIME_INDEX", "normalise_mnemonic", "quantity_for_mnemonic",
           "pint_unit"]
