"""Parameter validation shared by the lsd_core parameter dataclasses.

Every physical parameter is checked where it enters; a failure raises
:class:`ParameterError`, whose one-line message names the full config key, the
value and the allowed range, e.g. ``diff.ramp_angle_drive_deg=95: must be
between 0 and 90 degrees``.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any


class ParameterError(ValueError):
    """A parameter outside its allowed range; ``str()`` is one line for the user."""

    def __init__(self, key: str, value: Any, rule: str) -> None:
        self.key, self.value, self.rule = key, value, rule
        super().__init__(f"{key}={value!r}: {rule}")


def check_number(
    key: str,
    value: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float if it is a finite real number inside the range, else raise.

    ``low_open``/``high_open`` exclude the bound itself. ``unit`` is only used in the message.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(key, value, "must be a real number")
    value = float(value)
    lo_ok = value > low if low_open else value >= low
    hi_ok = value < high if high_open else value <= high
    if math.isfinite(value) and lo_ok and hi_ok:
        return value
    raise ParameterError(key, value, _range_text(low, high, low_open, high_open, unit))


def check_count(key: str, value: Any, low: int = 1, high: int = 10**6) -> int:
    """Return ``value`` if it is an integer in [low, high] (a number of plates or faces)."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ParameterError(key, value, f"must be an integer from {low} to {high}")
    return value


def check_fields(obj: Any, prefix: str, ranges: dict[str, tuple]) -> None:
    """Check each dataclass field of ``obj`` named in ``ranges`` with :func:`check_number`.

    ``ranges[name] = (low, high, low_open, high_open, unit)``; the key in a message is
    ``prefix.name``.
    """
    names = {f.name for f in fields(obj)}
    for name, (low, high, low_open, high_open, unit) in ranges.items():
        assert name in names, name
        value = check_number(
            f"{prefix}.{name}", getattr(obj, name), low, high,
            low_open=low_open, high_open=high_open, unit=unit,
        )
        object.__setattr__(obj, name, value)


def check_below(obj: Any, prefix: str, name: str, upper_name: str) -> None:
    """Raise unless field ``name`` of ``obj`` is below field ``upper_name`` (e.g. R_i < R_o)."""
    value, upper = getattr(obj, name), getattr(obj, upper_name)
    if value >= upper:
        raise ParameterError(f"{prefix}.{name}", value, f"must be below {upper_name}={upper:g}")


def _range_text(low: float, high: float, low_open: bool, high_open: bool, unit: str) -> str:
    unit = f" {unit}" if unit else ""
    if math.isinf(high):
        return f"must be {'>' if low_open else '>='} {low:g}{unit}"
    if math.isinf(low):
        return f"must be {'<' if high_open else '<='} {high:g}{unit}"
    ends = ("" if not low_open and not high_open else
            f" ({'excluding' if low_open else 'including'} {low:g},"
            f" {'excluding' if high_open else 'including'} {high:g})")
    return f"must be between {low:g} and {high:g}{unit}{ends}"
