"""formation_gym.arrays: read_only freezes the array it is given and hands back that same array."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.arrays import read_only


def test_read_only_freezes_the_array_in_place():
    array = np.arange(3.0)
    frozen = read_only(array)
    assert frozen is array and not array.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        array[0] = 1.0
    np.testing.assert_array_equal(array, [0.0, 1.0, 2.0])
