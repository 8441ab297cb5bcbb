"""The per-tick trace of a flight-stack run, filled by the C tick loop on both backends."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import Backend, CollisionEvent, CollisionKind
from formation_gym.firmware import ArmRequest, Mode

STARTS = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.5]])


def _stack(backend: Backend) -> FlightStack:
    stack = FlightStack(FlightStackConfig(num_vehicles=2, backend=backend))
    stack.reset(STARTS, np.zeros(2), np.random.default_rng(1))
    stack.controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM, position=STARTS + [0.5, 0.5, 0.5], yaw=0.2)
    return stack


def _run(stack: FlightStack, ticks: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Run ``ticks`` ticks one at a time and then once more all together; returns the trace of the long run
    and the states and energies each single tick ended in."""
    singles = []
    for _ in range(ticks):
        stack.run(1)
        singles.append((stack.states.packed.copy(), stack.meter.energy_j.copy()))
    stack.run(ticks)
    return stack.trace.rows[:ticks].copy(), stack.trace.energy_j[:ticks].copy(), singles


@pytest.mark.parametrize("backend", list(Backend))
def test_the_trace_holds_every_tick_of_the_last_run_bit_for_bit(backend):
    # Arrange: one stack flown tick by tick, a twin flown in one long run
    single, twin = _stack(backend), _stack(backend)
    # Act: a run longer than the trace held so far (it grows), after single ticks
    _, _, singles = _run(single, 12)
    twin.run(12)
    # Assert: each single tick's end state is the long run's trace row of that tick
    for stack in (single, twin):
        assert stack.trace.ticks == 12 and stack.trace.capacity >= 12
        np.testing.assert_array_equal(stack.trace.rows[11], stack.states.packed)
        np.testing.assert_array_equal(stack.trace.energy_j[11], stack.meter.energy_j)
        assert np.all(np.diff(stack.trace.energy_j[:12], axis=0) > 0)  # energy rises tick by tick
    for tick, (states, joules) in enumerate(singles):
        np.testing.assert_array_equal(twin.trace.rows[tick], states)
        np.testing.assert_array_equal(twin.trace.energy_j[tick], joules)
    single.close(), twin.close()


def test_ground_contacts_are_traced_with_their_tick():
    # Arrange: a vehicle resting on the ground with its motors stopped
    for backend in Backend:
        stack = FlightStack(FlightStackConfig(backend=backend))
        stack.reset(np.zeros((1, 3)), np.zeros(1), np.random.default_rng(0))
        # Act
        stack.run(4)
        # Assert
        trace = stack.trace
        assert trace.collision_ticks == (0, 1, 2, 3)
        assert trace.first_contact_tick(0, CollisionKind.GROUND) == 0
        assert trace.first_contact_tick(0, CollisionKind.OBSTACLE) is None
        stack.reset(np.zeros((1, 3)), np.zeros(1), np.random.default_rng(0))
        assert trace.ticks == 0 and trace.collisions == ()
        stack.close()


def test_tick_times_end_on_the_clock_of_the_step_and_first_tick_falls_back_to_the_last():
    trace = TickTrace(num_vehicles=1, dt=0.004, capacity=10)
    trace.ticks = 10
    end_s = 0.04 * 7
    assert trace.time_s(9, end_s) == end_s  # the last tick is the step's end, bit for bit
    assert trace.time_s(0, end_s) == pytest.approx(end_s - 0.036, abs=1e-15)
    assert first_tick(trace, lambda tick: tick >= 4) == 4
    assert first_tick(trace, lambda tick: tick >= 4, start=6) == 6
    assert first_tick(trace, lambda tick: False) == 9
    trace.energy_j[3] = [7200.0]
    assert trace.completion(3, end_s) == (trace.time_s(3, end_s), [2.0])
    trace.collisions, trace.collision_ticks = (CollisionEvent(0, CollisionKind.GROUND, -1, 0.1),), (5,)
    assert trace.first_contact_tick(0, CollisionKind.GROUND) == 5
