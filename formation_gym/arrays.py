"""Array helpers shared across the packages."""

from __future__ import annotations

import numpy as np


def read_only(array: np.ndarray) -> np.ndarray:
    """``array``, made read-only in place (for an array that many readers share, none of which may write it)."""
    array.setflags(write=False)
    return array
