"""Each aerodynamic effect pushes the right way with the stated magnitude."""

from __future__ import annotations

import math

import numpy as np
import pytest

from formation_gym.envs.world import AeroEffect, Backend, World, WindSpec, WorldSpec
from formation_gym.envs.world.spec import AIR_DENSITY
from formation_gym.envs.world.wind import WindField

EAST_WIND = WindSpec(mean=(5.0, 0.0, 0.0))

#: NumPy references of the world kernel's formulas (envs/world/src/fg_world.c), written independently.
GROUND_EFFECT_MIN_HEIGHT_RADII = 0.5
WAKE_SPREADING_RATE = 0.1


def ground_effect_factor(rotor_height: np.ndarray, rotor_radius: float) -> np.ndarray:
    """T_IGE / T_OGE = 1 / (1 - (R / (4 z))^2), Cheeseman & Bennett (1955).

    Args:
        rotor_height: (N, 4) height of each rotor hub above the ground, m.
        rotor_radius: R, m.

    Returns:
        (N, 4) thrust factors >= 1, capped at the value for z = R/2 (4/3); the
        formula's pole at z = R/4 is outside its validity.
    """
    height = np.maximum(rotor_height, GROUND_EFFECT_MIN_HEIGHT_RADII * rotor_radius)
    ratio = rotor_radius / (4.0 * height)
    return 1.0 / (1.0 - ratio * ratio)


def downwash_velocity(
    positions: np.ndarray, total_thrust: np.ndarray, disk_area_total: float, air_density: float
) -> np.ndarray:
    """Downward air velocity that the wakes of the other vehicles induce at each vehicle, (N, 3) m/s, world ENU.

    Model (momentum theory + a turbulent round jet): a vehicle of thrust T and
    total disk area A leaves a fully developed wake of velocity
    w_0 = 2 sqrt(T / (2 rho A)) and radius R_0 = sqrt(A / pi) / sqrt(2)
    (the contracted wake). Below it the jet widens linearly,
    R(dz) = R_0 + k dz with k = :data:`WAKE_SPREADING_RATE`; conserving
    momentum flux gives a centreline speed w_0 R_0 / R(dz) and a Gaussian
    radial profile exp(-(r / R)^2). Only vehicles below the source (dz > 0)
    are affected. Tilt of the source is ignored.

    Args:
        positions: (N, 3) world ENU, m.
        total_thrust: (N,) total rotor thrust of each vehicle, N.
        disk_area_total: A, the summed disk area of one vehicle's rotors, m^2.
        air_density: rho, kg/m^3.
    """
    count = positions.shape[0]
    velocity = np.zeros((count, 3))
    if count < 2:
        return velocity
    wake_speed = 2.0 * np.sqrt(np.maximum(total_thrust, 0.0) / (2.0 * air_density * disk_area_total))
    wake_radius = math.sqrt(disk_area_total / math.pi) / math.sqrt(2.0)
    # dz[i, j] = height of source j above receiver i; r[i, j] = horizontal distance.
    dz = positions[None, :, 2] - positions[:, None, 2]
    offset = positions[None, :, :2] - positions[:, None, :2]
    radial = np.hypot(offset[..., 0], offset[..., 1])
    below = dz > 0.0
    jet_radius = wake_radius + WAKE_SPREADING_RATE * np.where(below, dz, 0.0)
    speed = wake_speed[None, :] * (wake_radius / jet_radius) * np.exp(-((radial / jet_radius) ** 2))
    velocity[:, 2] = -np.where(below, speed, 0.0).sum(axis=1)
    return velocity



def _hover_ticks(spec: WorldSpec, start, ticks: int, backend=Backend.ANALYTIC):
    with World(spec=spec, backend=backend, num_vehicles=len(start)) as world:
        world.reset(np.array(start, dtype=float), hover=True, seed=0)
        command = np.full((len(start), 4), world.vehicle.hover_rotor_speed)
        for _ in range(ticks):
            states = world.step(command)
        return world, states


def test_body_drag_in_wind_accelerates_downwind_by_half_rho_cda_v_squared():
    spec = WorldSpec(ground=False, effects={AeroEffect.BODY_DRAG, AeroEffect.WIND}, wind=EAST_WIND)
    world, states = _hover_ticks(spec, [(0.0, 0.0, 10.0)], ticks=5)
    frame = world.vehicle.airframe
    expected = 0.5 * AIR_DENSITY * frame.body_drag_area[0] * 5.0**2 / frame.mass
    assert states.velocity[0, 0] / states.time == pytest.approx(expected, rel=0.02)
    assert abs(states.velocity[0, 1]) < 1e-9
    # The airspeed seen by the vehicle is its velocity minus the wind, in body axes (yaw 0).
    assert states.airspeed_body[0, 0] == pytest.approx(states.velocity[0, 0] - 5.0)


def test_rotor_drag_is_linear_in_rotor_speed_and_airspeed():
    spec = WorldSpec(ground=False, effects={AeroEffect.ROTOR_DRAG, AeroEffect.WIND}, wind=EAST_WIND)
    world, states = _hover_ticks(spec, [(0.0, 0.0, 10.0)], ticks=5)
    frame = world.vehicle.airframe
    expected = frame.rotor_drag_coefficient * 4 * world.vehicle.hover_rotor_speed * 5.0 / frame.mass
    assert states.velocity[0, 0] / states.time == pytest.approx(expected, rel=0.02)


def test_ground_effect_follows_cheeseman_bennett_and_fades_with_height():
    radius = 0.127
    factor = ground_effect_factor(np.array([[radius, 2 * radius, 10.0, 0.0]]), radius)
    np.testing.assert_allclose(factor[0, :3], [1 / (1 - 1 / 16), 1 / (1 - 1 / 64), 1 / (1 - (radius / 40) ** 2)])
    assert factor[0, 3] == pytest.approx(4 / 3)  # capped below z = R/2
    spec = WorldSpec(effects={AeroEffect.GROUND_EFFECT})
    world, low = _hover_ticks(spec, [(0.0, 0.0, 0.2)], ticks=1, backend=Backend.PYBULLET)
    plain = world.vehicle.airframe.thrust_coefficient * low.rotor_speeds**2
    np.testing.assert_allclose(low.rotor_thrusts / plain, ground_effect_factor(np.full((1, 4), 0.2), radius), rtol=1e-3)
    _, climbing = _hover_ticks(spec, [(0.0, 0.0, 0.2)], ticks=50, backend=Backend.PYBULLET)
    assert climbing.velocity[0, 2] > 0.03  # hover speed lifts more than the weight near the ground (+2.6 %)
    _, high = _hover_ticks(spec, [(0.0, 0.0, 5.0)], ticks=50, backend=Backend.PYBULLET)
    assert abs(high.velocity[0, 2]) < 1e-3


def test_downwash_pushes_only_the_vehicle_below():
    spec = WorldSpec(ground=False, effects={AeroEffect.DOWNWASH, AeroEffect.BODY_DRAG})
    _, states = _hover_ticks(spec, [(0.0, 0.0, 3.0), (0.0, 0.0, 2.0), (4.0, 0.0, 2.0)], ticks=25)
    upper, lower, aside = states.velocity[:, 2]
    assert upper == pytest.approx(0.0, abs=1e-9)
    assert lower < -0.05
    assert abs(aside) < 1e-4
    # Relative to the descending wake, the lower vehicle is climbing: positive axial inflow.
    assert states.airspeed_body[1, 2] > 1.0


def test_downwash_speed_matches_momentum_theory_at_the_source():
    # Arrange: two hovering vehicles, one a hair above the other; the kernel's air velocity shows in the
    # lower one's body airspeed (at rest, yaw 0: airspeed = -air).
    spec = WorldSpec(ground=False, effects={AeroEffect.DOWNWASH})
    with World(spec=spec, num_vehicles=2) as world:
        states = world.reset(np.array([[0.0, 0.0, 2.0 + 1e-9], [0.0, 0.0, 2.0]]), hover=True)
        total_thrust = float(states.rotor_thrusts[0].sum())
        area = 4 * world.vehicle.rotor_disk_area
    # Act: the NumPy reference of the same wake
    reference = downwash_velocity(states.position, states.rotor_thrusts.sum(axis=1), area, AIR_DENSITY)
    # Assert: 2 v_h at the source, nothing on the upper vehicle
    hover_induced = np.sqrt(total_thrust / (2 * AIR_DENSITY * area))
    assert states.airspeed_body[1, 2] == pytest.approx(2 * hover_induced, rel=1e-6)
    assert states.airspeed_body[0, 2] == 0.0
    np.testing.assert_allclose(-states.airspeed_body[:, 2], reference[:, 2], rtol=1e-12)


def test_dryden_turbulence_has_the_requested_mean_and_sigma():
    field = WindField(WindSpec(mean=(3.0, 0.0, 0.0), turbulence_intensity=(1.0, 0.7, 0.4), length_scale=(20.0, 20.0, 5.0)), 0.004)
    field.reset(np.random.default_rng(7))
    samples = np.array([field.step().copy() for _ in range(100_000)])
    np.testing.assert_allclose(samples.mean(axis=0), [3.0, 0.0, 0.0], atol=0.25)
    np.testing.assert_allclose(samples.std(axis=0), [1.0, 0.7, 0.4], rtol=0.25)
    # Correlated over the Dryden time scale L/V, not white: neighbouring samples are nearly equal.
    assert np.corrcoef(samples[:-1, 0], samples[1:, 0])[0, 1] > 0.99
