"""The noisy estimate (made in C, in the tick loop) has the stated error levels and correlation times, replays
under a seed, and a noisy hover still holds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.sensors import NoisyEstimator, SensorSuite
from formation_gym.envs.world import Backend
from formation_gym.envs.world.states import VehicleStates
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest, Mode

DT = 0.004
SUITE = SensorSuite()
#: Vehicles whose errors sample the stationary distributions at one instant, and the ticks observed (6 s).
COUNT, TICKS = 600, 1500


def _still_states(count: int) -> VehicleStates:
    rng = np.random.default_rng(3)
    quaternion = rng.normal(size=(count, 4))
    return VehicleStates.from_fields(
        0.0,
        position=np.tile([1.0, 2.0, 3.0], (count, 1)),
        quaternion=quaternion / np.linalg.norm(quaternion, axis=1, keepdims=True),
        velocity=np.tile([0.5, -0.2, 0.1], (count, 1)),
        body_rates=np.tile([0.01, 0.02, -0.03], (count, 1)),
        rotor_speeds=np.full((count, 4), 500.0),
        rotor_thrusts=np.full((count, 4), 3.7),
        airspeed_body=np.tile([0.1, 0.2, 0.3], (count, 1)),
    )


def _attitude_errors(truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """(…, 3) the small rotation e, rad, with estimate = truth (x) [e/2, 1] / |[e/2, 1]|."""
    x1, y1, z1, w1 = np.moveaxis(truth, -1, 0)
    x2, y2, z2, w2 = np.moveaxis(estimate, -1, 0)
    relative = np.stack([w1 * x2 - x1 * w2 - y1 * z2 + z1 * y2, w1 * y2 + x1 * z2 - y1 * w2 - z1 * x2,
                         w1 * z2 - x1 * y2 + y1 * x2 - z1 * w2, w1 * w2 + x1 * x2 + y1 * y2 + z1 * z2], axis=-1)
    return 2.0 * relative[..., :3] / relative[..., 3:]


@pytest.fixture(scope="module")
def flown() -> tuple[VehicleStates, np.ndarray]:
    """The truth and (TICKS, COUNT, 24) estimate rows of COUNT still vehicles, each seeded with its index."""
    estimator = NoisyEstimator(SUITE, COUNT, DT)
    estimator.reset(np.arange(COUNT, dtype=np.uint64) + 100)
    truth = _still_states(COUNT)
    return truth, np.array([estimator.estimate(truth).packed for _ in range(TICKS)])


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(a * b) / math.sqrt(np.mean(a * a) * np.mean(b * b)))


def test_gps_errors_have_the_suites_sigma_and_correlation_time_and_are_held_between_fixes(flown):
    truth, rows = flown
    error = rows[:, :, 0:2] - truth.position[:, 0:2]
    velocity_error = rows[:, :, 3:6] - truth.velocity
    period = round(1.0 / (SUITE.gps_rate_hz * DT))
    # held between fixes: horizontal position and velocity change only at ticks 0, 25, 50, ...
    held = rows[:, :, [0, 1, 3, 4, 5]]
    changes = np.flatnonzero(np.any(np.diff(held, axis=0) != 0.0, axis=(1, 2))) + 1
    assert changes.tolist() == list(range(period, TICKS, period))
    assert np.std(error[-1]) == pytest.approx(SUITE.gps_horizontal_sigma_m, rel=0.1)
    assert np.std(velocity_error[-1]) == pytest.approx(SUITE.gps_velocity_sigma_m_s, rel=0.1)
    lag_s = 5.0
    lag = round(lag_s / DT)
    assert _correlation(error[0], error[lag]) == pytest.approx(math.exp(-lag_s / SUITE.gps_correlation_s), abs=0.03)
    assert abs(_correlation(velocity_error[0], velocity_error[period])) < 0.1  # white from fix to fix


def test_barometer_white_noise_and_drift_have_the_suites_sigmas(flown):
    truth, rows = flown
    error = rows[:, :, 2] - truth.position[:, 2]
    assert np.std(error[-1]) == pytest.approx(math.hypot(SUITE.baro_sigma_m, SUITE.baro_drift_sigma_m), rel=0.1)
    # tick to tick the drift hardly moves: the difference is the white part, twice over
    assert np.std(np.diff(error, axis=0)) / math.sqrt(2.0) == pytest.approx(SUITE.baro_sigma_m, rel=0.1)
    drift = error.mean(axis=0)  # the white part averages out over 1500 ticks
    assert np.std(drift) == pytest.approx(SUITE.baro_drift_sigma_m, rel=0.1)


def test_attitude_error_is_a_small_rotation_with_the_suites_sigma_and_correlation_time(flown):
    truth, rows = flown
    error = _attitude_errors(truth.quaternion, rows[:, :, 6:10])
    np.testing.assert_allclose(np.linalg.norm(rows[:, :, 6:10], axis=2), 1.0, atol=1e-15)
    assert np.std(error[-1]) == pytest.approx(SUITE.attitude_sigma_rad, rel=0.1)
    lag_s = 1.0
    lag = round(lag_s / DT)
    assert _correlation(error[0], error[lag]) == pytest.approx(math.exp(-lag_s / SUITE.attitude_correlation_s), abs=0.03)


def test_gyro_white_noise_and_bias_have_the_suites_sigmas(flown):
    truth, rows = flown
    error = rows[:, :, 10:13] - truth.body_rates
    white = SUITE.gyro_noise_density / math.sqrt(DT)
    assert np.std(np.diff(error, axis=0)) / math.sqrt(2.0) == pytest.approx(white, rel=0.1)
    assert np.std(error.mean(axis=0)) == pytest.approx(SUITE.gyro_bias_sigma_rad_s, rel=0.1)


def test_the_rotor_and_airspeed_columns_are_the_true_ones_and_no_noise_is_the_truth(flown):
    truth, rows = flown
    np.testing.assert_array_equal(rows[-1, :, 13:], truth.packed[:, 13:])
    silent = SensorSuite(**{name: 0.0 for name in ("gps_horizontal_sigma_m", "gps_velocity_sigma_m_s", "baro_sigma_m",
                                                   "baro_drift_sigma_m", "attitude_sigma_rad", "gyro_noise_density",
                                                   "gyro_bias_sigma_rad_s")})
    estimator = NoisyEstimator(silent, 3, DT)
    states = _still_states(3)
    for _ in range(30):
        np.testing.assert_array_equal(estimator.estimate(states).packed, states.packed)


def _estimates(seeds: list[int], ticks: int = 60) -> np.ndarray:
    estimator = NoisyEstimator(SUITE, len(seeds), DT)
    estimator.reset(seeds)
    truth = _still_states(len(seeds))
    return np.array([estimator.estimate(truth).packed for _ in range(ticks)])


def test_same_seed_same_noise_and_each_vehicle_has_its_own_stream():
    first, second, third = _estimates([5, 9]), _estimates([5, 9]), _estimates([6, 9])
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(first[:, 0], third[:, 0])
    np.testing.assert_array_equal(first[:, 1], third[:, 1])  # vehicle 1's stream is its seed's alone
    estimator = NoisyEstimator(SUITE, 3, DT)
    estimator.reset([1, 2, 3])
    truth = _still_states(3)
    for _ in range(10):
        estimator.estimate(truth)
    estimator.reset_vehicles([1], [9])  # vehicle 1 starts over as vehicle 1 seeded 9 did
    again = np.array([estimator.estimate(truth).packed for _ in range(60)])
    np.testing.assert_array_equal(again[:, 1], first[:, 1])


def test_bad_seeds_and_levels_are_rejected():
    estimator = NoisyEstimator(SUITE, 2, DT)
    with pytest.raises(ConfigError, match="seeds"):
        estimator.reset([1])
    with pytest.raises(ConfigError, match="seeds"):
        estimator.reset([1, -1])
    with pytest.raises(ConfigError, match="seeds"):
        estimator.reset([1, 2**64])
    with pytest.raises(ConfigError, match="indices"):
        estimator.reset_vehicles([2], [1])
    with pytest.raises(ConfigError, match="gps_rate_hz"):
        SensorSuite(gps_rate_hz=0.0)
    with pytest.raises(ConfigError, match="baro_sigma_m"):
        SensorSuite(baro_sigma_m=-1.0)


def _noisy_hover(backend: Backend, seed: int, ticks: int) -> tuple[FlightStack, np.ndarray]:
    """Two vehicles holding position at 2 m in the C tick loop on the noisy estimate; their traced rows."""
    stack = FlightStack(FlightStackConfig(num_vehicles=2, backend=backend, sensors=SUITE))
    starts = np.array([[0.0, 0.0, 2.0], [4.0, 0.0, 2.0]])
    stack.reset(starts, np.zeros(2), np.random.default_rng(seed))
    stack.controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM, position=starts, yaw=0.0)
    rows = []
    for _ in range(ticks // 25):
        stack.controller.mark_fresh()
        stack.run(25)
        rows.append(stack.trace.rows[:25].copy())
    return stack, np.concatenate(rows)


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_a_noisy_hover_holds_and_replays_under_its_seed(backend):
    # Act: 8 s of position hold, twice with one seed and once with another
    stack, rows = _noisy_hover(backend, seed=4, ticks=2000)
    _, again = _noisy_hover(backend, seed=4, ticks=2000)
    _, other = _noisy_hover(backend, seed=5, ticks=2000)
    # Assert: the same flight bit for bit, another under another seed; the flight holds within the GPS error
    np.testing.assert_array_equal(rows, again)
    assert not np.array_equal(rows[:, :, 0:3], other[:, :, 0:3])
    starts = np.array([[0.0, 0.0, 2.0], [4.0, 0.0, 2.0]])
    horizontal = np.linalg.norm(rows[:, :, 0:2] - starts[:, 0:2], axis=2)
    assert horizontal.max() < 3.0 * math.sqrt(2.0) * SUITE.gps_horizontal_sigma_m
    assert np.abs(rows[:, :, 2] - 2.0).max() < 3.0 * math.hypot(SUITE.baro_sigma_m, SUITE.baro_drift_sigma_m)
    assert stack.estimator is not None and not np.array_equal(stack.estimator.estimates[:, 0:13], rows[-1, :, 0:13])
    stack.close()
