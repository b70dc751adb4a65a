"""Type tests shared by the parameter dataclasses (NumPy scalars count, bools do not)."""

from __future__ import annotations

import math
import numbers


def is_real(value: object) -> bool:
    """A finite real number (``int``, ``float`` or a NumPy scalar), not a bool."""
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(float(value)))


def is_integer(value: object) -> bool:
    """An integer (``int`` or a NumPy integer), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)
