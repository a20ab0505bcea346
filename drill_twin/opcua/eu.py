"""Engineering units of the OPC UA variables: UN/CEFACT Recommendation 20 common codes as EUInformation
(OPC UA Part 8, 5.6.3: UnitId = the code's ASCII bytes as one integer, namespace UNITS_NAMESPACE)."""
from __future__ import annotations

UNITS_NAMESPACE = "http://www.opcfoundation.org/UA/units/un/cefact"

# twin unit (as in drill_twin's names) -> (UN/CEFACT common code, display name, description)
UNECE: dict[str, tuple[str, str, str]] = {
    "N": ("NEW", "N", "newton"),
    "N*m": ("NU", "N·m", "newton metre"),
    "rpm": ("RPM", "r/min", "revolutions per minute"),
    "m": ("MTR", "m", "metre"),
    "m/s": ("MTS", "m/s", "metre per second"),
    "A": ("AMP", "A", "ampere"),
    "V": ("VLT", "V", "volt"),
    "s": ("SEC", "s", "second"),
    "ms": ("C26", "ms", "millisecond"),
    "1": ("C62", "1", "one"),
}


def unit_id(code: str) -> int:
    """OPC UA UnitId of a UN/CEFACT common code: `RPM` -> 0x52504D (Part 8, 5.6.3)."""
    if not 1 <= len(code) <= 3 or not code.isascii():
        raise ValueError(f"not a UN/CEFACT common code: {code!r}")
    value = 0
    for ch in code:
        value = (value << 8) | ord(ch)
    return value


def eu_information(unit: str):
    """ua.EUInformation of a twin unit (`N`, `N*m`, `rpm`, ...)."""
    from asyncua import ua

    code, display, description = UNECE[unit]
    return ua.EUInformation(NamespaceUri=UNITS_NAMESPACE, UnitId=unit_id(code),
                            DisplayName=ua.LocalizedText(display), Description=ua.LocalizedText(description))
