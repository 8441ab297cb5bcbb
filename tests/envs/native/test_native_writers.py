"""The C writers refuse to work half-made and refuse malformed plans, with Python errors, never a crash."""

import numpy as np
import pytest

from formation_gym.envs.native import _env_step

WRITERS = ((_env_step.ActionWriter, 3), (_env_step.ObservationWriter, 6), (_env_step.FormationWriter, 8))


@pytest.mark.parametrize(("writer", "arguments"), WRITERS)
def test_a_writer_that_was_never_initialised_raises(writer, arguments):
    with pytest.raises(RuntimeError, match="not initialised"):
        writer.__new__(writer).write(*([None] * arguments))


def test_a_failed_initialisation_leaves_a_writer_that_raises_and_cannot_be_redone():
    writer = _env_step.ObservationWriter.__new__(_env_step.ObservationWriter)
    with pytest.raises(ValueError, match="low"):
        writer.__init__(3, 5.0, np.zeros((0, 8)), 0, np.zeros(3), np.zeros(3))  # bounds of the wrong size
    with pytest.raises(RuntimeError, match="initialised once"):
        writer.__init__(3, 5.0, np.zeros((0, 8)), 0, np.zeros(32), np.zeros(32))
    with pytest.raises(RuntimeError, match="not initialised"):
        writer.write(*([None] * 6))


def test_a_plan_addressing_outside_the_packet_is_refused():
    packets = np.zeros(1, dtype=[("value", "f8"), ("sequence", "u4"), ("mode", "i4"), ("arm", "i4")])
    fields = np.array([[0.0, 0.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="outside"):
        _env_step.ActionWriter(packets.view(np.uint8), 1, 1, 1, fields, np.array([64.0]), None, (0, 12, 16, 8))
    with pytest.raises(ValueError, match="inside the packet"):
        _env_step.ActionWriter(packets.view(np.uint8), 1, 1, 1, fields, np.array([0.0]), None, (0, 12, 40, 8))
    writer = _env_step.ActionWriter(packets.view(np.uint8), 1, 1, 1, fields, np.array([0.0]), None, (3, 12, 16, 8))
    assert writer.write(np.array([0.5]), 1, None) == 0
    assert packets.tolist() == [(0.5, 1, 3, 1)]
