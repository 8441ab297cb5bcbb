"""The world kernel (src/fg_world.c) through the world: motor lag, thrust, state packing."""

import math

import numpy as np
import pybullet
import pytest

from formation_gym.envs.world import World, WorldSpec
from formation_gym.errors import NonFiniteInputError


def _hovering(count: int) -> World:
    """``count`` vehicles in free air (no ground), rotors at hover speed."""
    world = World(num_vehicles=count, spec=WorldSpec(ground=False))
    world.reset(np.column_stack([np.arange(count, dtype=float), np.zeros(count), np.full(count, 10.0)]), hover=True)
    return world


def test_motor_lag_and_thrust_follow_the_first_order_formula():
    with _hovering(2) as world:
        vehicle, start = world.vehicle, world.vehicle.hover_rotor_speed
        commands = np.array([[-5.0, 100.0, 500.0, 1e6], [300.0, 400.0, 200.0, 0.0]])
        states = world.step(commands)
    target = np.clip(commands, 0.0, vehicle.airframe.max_rotor_speed)
    gain = 1.0 - math.exp(-0.004 / vehicle.airframe.motor_time_constant)
    np.testing.assert_allclose(states.rotor_speeds, start + (target - start) * gain, rtol=1e-15)
    np.testing.assert_array_equal(states.rotor_thrusts, vehicle.airframe.thrust_coefficient * states.rotor_speeds * states.rotor_speeds)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_command_changes_nothing(bad):
    with _hovering(2) as world:
        before = world.states
        commands = np.full((2, 4), 400.0)
        commands[1, 2] = bad
        with pytest.raises(NonFiniteInputError):
            world.step(commands)
        np.testing.assert_array_equal(world.states.packed, before.packed)


def test_strided_commands_are_read_row_by_row():
    wide = np.arange(3 * 7, dtype=float).reshape(3, 7) * 50.0
    with _hovering(3) as strided, _hovering(3) as contiguous:
        np.testing.assert_array_equal(strided.step(wide[:, 2:6]).packed, contiguous.step(np.ascontiguousarray(wide[:, 2:6])).packed)


def test_packed_states_are_the_body_frame_rates_and_airspeed():
    with World(num_vehicles=2) as world:
        world.reset(np.array([[0.0, 0.0, 1.0], [2.0, 0.0, 1.0]]), np.array([0.4, -1.1]), hover=True)
        for _ in range(30):
            states = world.step(np.array([[700.0, 760.0, 720.0, 690.0], [650.0, 640.0, 700.0, 720.0]]))
        rotation = world.rotation_matrices
        backend = world.backend
        angular_world = np.array([pybullet.getBaseVelocity(body, backend.client)[1] for body in backend.bodies])
        assert np.linalg.norm(angular_world) > 0.1
        np.testing.assert_allclose(np.einsum("nij,nj->ni", rotation, states.body_rates), angular_world, atol=1e-12)
        np.testing.assert_allclose(np.einsum("nji,nj->ni", rotation, states.velocity), states.airspeed_body, atol=1e-12)
        np.testing.assert_array_equal(states.rotor_speeds, world.motors.speeds)
        thrust_coefficient = world.vehicle.airframe.thrust_coefficient
        np.testing.assert_array_equal(states.rotor_thrusts, thrust_coefficient * states.rotor_speeds * states.rotor_speeds)
