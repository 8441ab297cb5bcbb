"""Every flight mode, arming, landed/crashed detection and the failsafe, flown on the NumPy plant."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from formation_gym.firmware import (
    ArmRequest,
    FlightController,
    MissionItem,
    Mode,
    RthPhase,
    Status,
    load_settings,
)
from formation_gym.vehicles import GRAVITY, load_vehicle


def _airborne(vehicle, plant_module, gains="line", position=(0.0, 0.0, 1.0), velocity=None, settings="default"):
    controller = FlightController(vehicle, gains=gains, settings=settings)
    plant = plant_module.RigidBodyPlant(vehicle)
    plant.reset(np.array([position]), None if velocity is None else np.array([velocity]))
    return controller, plant


def _streaming(controller, mode, first_arm=True, **fields):
    def commands(k: int) -> None:
        arm = ArmRequest.ARM if (k == 0 and first_arm) else ArmRequest.KEEP
        controller.command(mode, arm=arm, **fields)
    return commands


def _euler(controller) -> np.ndarray:
    return np.array(controller.outputs["euler"][0])


def test_firmware_direct_motors_clamps_to_rotor_limits(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module)
    frame = f450.airframe
    log = plant_module.fly(controller, plant, 2, _streaming(controller, Mode.DIRECT_MOTORS,
                                                           rotor_speeds=[500.0, 10.0, 9e3, 600.0]))
    np.testing.assert_array_equal(log["rotor_speeds"][-1, 0],
                                  [500.0, frame.min_rotor_speed, frame.max_rotor_speed, 600.0])
    assert log["status"][-1, 0] & Status.SATURATED


def test_firmware_attitude_mode_tracks_roll_pitch_yaw(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module, gains="spiral")
    weight = f450.airframe.mass * GRAVITY
    plant_module.fly(controller, plant, 500, _streaming(controller, Mode.ATTITUDE, thrust=weight / math.cos(0.1),
                                                        roll=0.1, pitch=0.0, yaw=0.5))
    np.testing.assert_allclose(_euler(controller), [0.1, 0.0, 0.5], atol=1e-2)


def test_firmware_altitude_hold_reaches_the_commanded_height(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module, gains="spiral")
    plant_module.fly(controller, plant, 750, _streaming(controller, Mode.ALTITUDE_HOLD, position=[0.0, 0.0, 2.0]))
    assert abs(plant.position[0, 2] - 2.0) < 0.01


def test_firmware_position_hold_returns_to_the_entry_point(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module, gains="spiral", position=(3.0, -2.0, 1.5),
                                  velocity=(1.0, 0.5, 0.3))
    # command.position is ignored in POSITION_HOLD: the entry point (3, -2, 1.5) is held.
    plant_module.fly(controller, plant, 1250, _streaming(controller, Mode.POSITION_HOLD, position=[9.0, 9.0, 9.0]))
    np.testing.assert_allclose(plant.position[0], [3.0, -2.0, 1.5], atol=0.02)


def test_firmware_velocity_mode_flies_the_clipped_velocity(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module, gains="spiral")
    settings = controller.settings
    # The reference jumps to the clipped velocity at once; the position loop catches up within ~6 s.
    log = plant_module.fly(controller, plant, 2000, _streaming(controller, Mode.VELOCITY, velocity=[30.0, 0.0, 9.0],
                                                              yaw_rate=0.2))
    velocity = (log["position"][-1, 0] - log["position"][-251, 0]) / 1.0  # over the last second
    np.testing.assert_allclose(velocity, [settings.max_horizontal_speed, 0.0, settings.max_vertical_speed], atol=0.02)
    assert abs(_euler(controller)[2] - 0.2 * 8.0) < 0.01


def test_firmware_trajectory_mode_reaches_the_reference_yawing_across_pi(f450, plant_module) -> None:
    controller, plant = _airborne(f450, plant_module, gains="spiral")
    plant.reset(np.array([[0.0, 0.0, 1.0]]), None, (math.sin(1.5), math.cos(1.5)))  # yaw 3.0 rad
    yaws = []
    plant_module.fly(controller, plant, 1250, lambda k: (
        controller.command(Mode.TRAJECTORY, arm=ArmRequest.ARM if k == 0 else ArmRequest.KEEP,
                           position=[1.0, 1.0, 2.2], yaw=-3.0), yaws.append(_euler(controller)[2])))
    np.testing.assert_allclose(plant.position[0], [1.0, 1.0, 2.2], atol=0.01)
    assert abs(_euler(controller)[2] + 3.0) < 0.01
    assert min(abs(y) for y in yaws[1:]) > 2.5  # the short way, through +-pi, not back through 0


def test_firmware_mission_visits_every_waypoint_at_its_leg_speed(f450, plant_module) -> None:
    items = [MissionItem((2.0, 0.0, 1.0), 0.0, 1.0), MissionItem((2.0, 2.0, 2.0), 1.5, 2.0),
             MissionItem((0.0, 0.0, 1.0), 3.0, 0.5)]
    controller, plant = _airborne(f450, plant_module, gains="spiral")
    controller.upload_mission(0, items, acceptance_radius=0.1)
    log = plant_module.fly(controller, plant, 5000, _streaming(controller, Mode.MISSION))
    assert log["status"][-1, 0] & Status.MISSION_COMPLETE
    for item in items:
        assert np.linalg.norm(log["position"][:, 0] - item.position, axis=1).min() < 0.1
    reference_speed = np.linalg.norm(np.diff(log["position_reference"][:, 0], axis=0), axis=1) / 0.004
    assert reference_speed.max() <= 2.0 + 1e-6
    np.testing.assert_allclose(plant.position[0], items[-1].position, atol=0.02)


def test_firmware_mission_upload_rejects_bad_items(f450) -> None:
    controller = FlightController(f450)
    with pytest.raises(Exception, match="mission"):
        controller.upload_mission(0, [MissionItem((0.0, 0.0, 1.0), 0.0, 99.0)], acceptance_radius=0.2)
    with pytest.raises(Exception, match="mission"):
        controller.upload_mission(0, [MissionItem((0.0, 0.0, 1.0), 0.0, 1.0)] * 65, acceptance_radius=0.2)


def test_firmware_commanded_rth_climbs_flies_home_lands_and_disarms(f450, plant_module) -> None:
    settings = dataclasses.replace(load_settings(), rth_climb_height=3.0, land_start_height=1.0)
    controller = FlightController(f450, gains="spiral", settings=settings)
    plant = plant_module.RigidBodyPlant(f450)
    plant.reset(np.zeros((1, 3)))  # on the ground: home is latched here at arming

    def commands(k: int) -> None:
        if k < 1500:
            controller.command(Mode.TRAJECTORY, arm=ArmRequest.ARM if k == 0 else ArmRequest.KEEP,
                               position=[4.0, 3.0, 1.0])
        else:
            controller.command(Mode.RETURN_TO_HOME)

    log = plant_module.fly(controller, plant, 6000, commands)
    phases = [RthPhase(int(p)) for p in np.unique(log["rth_phase"][:, 0])]
    assert phases == list(RthPhase)
    assert abs(log["position"][:, 0, 2].max() - 3.0) < 0.05
    status = Status(int(log["status"][-1, 0]))
    assert Status.RTH_COMPLETE in status and Status.LANDED in status and Status.ARMED not in status
    assert np.linalg.norm(plant.position[0, :2]) < 0.05 and plant.position[0, 2] == 0.0
    np.testing.assert_array_equal(log["rotor_speeds"][-1, 0], 0.0)


def test_firmware_arming_is_refused_when_tilted_or_in_flight(f450, level) -> None:
    controller = FlightController(f450)
    tilted = dict(level, quaternion=np.array([[math.sin(0.4), 0.0, 0.0, math.cos(0.4)]]))  # 0.8 rad roll
    controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
    status = Status(int(controller.step(**tilted)[0]))
    assert Status.ARM_REJECTED in status and Status.ARMED not in status
    np.testing.assert_array_equal(controller.rotor_speeds, 0.0)
    controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
    assert Status.ARMED in Status(int(controller.step(**level)[0]))
    moving = dict(level, velocity=np.array([[0.0, 0.0, 1.0]]))
    for _ in range(10):
        controller.step(**moving)
    controller.command(Mode.POSITION_HOLD, arm=ArmRequest.DISARM)
    status = Status(int(controller.step(**moving)[0]))
    assert Status.ARM_REJECTED in status and Status.ARMED in status


def test_firmware_crash_is_detected_and_disarms(f450, level) -> None:
    controller = FlightController(f450)
    controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
    controller.step(**level)
    upside_down = dict(level, quaternion=np.array([[1.0, 0.0, 0.0, 0.0]]))
    crash_steps = math.ceil(controller.settings.crash_time / controller.settings.dt)
    for _ in range(crash_steps - 1):
        assert Status.CRASHED not in Status(int(controller.step(**upside_down)[0]))
    status = Status(int(controller.step(**upside_down)[0]))
    assert Status.CRASHED in status and Status.ARMED not in status
    np.testing.assert_array_equal(controller.rotor_speeds, 0.0)
    controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
    assert Status.ARM_REJECTED in Status(int(controller.step(**level)[0]))


def test_firmware_link_loss_on_the_ground_disarms(f450, plant_module) -> None:
    controller = FlightController(f450)
    plant = plant_module.RigidBodyPlant(f450)
    plant.reset(np.zeros((1, 3)))
    timeout_steps = round(controller.settings.failsafe_timeout / controller.settings.dt)
    # Armed and idling on the ground (no thrust demand), then the uplink goes silent.
    log = plant_module.fly(controller, plant, timeout_steps + 5,
                           lambda k: controller.command(Mode.ATTITUDE, arm=ArmRequest.ARM, thrust=0.0) if k == 0 else None)
    assert log["status"][timeout_steps - 1, 0] & Status.ARMED
    status = Status(int(log["status"][-1, 0]))
    assert Status.FAILSAFE in status and Status.ARMED not in status


def test_firmware_x_layout_crazyflie_holds_position(plant_module) -> None:
    crazyflie = load_vehicle("crazyflie2")
    controller, plant = _airborne(crazyflie, plant_module, gains="spiral", velocity=(0.3, -0.2, 0.0))
    plant_module.fly(controller, plant, 1250, _streaming(controller, Mode.POSITION_HOLD))
    np.testing.assert_allclose(plant.position[0], [0.0, 0.0, 1.0], atol=0.01)


def test_firmware_velocity_mode_clips_horizontal_speed_exactly_at_the_limit(f450) -> None:
    # At the limit's last bits: norms within a few ulps of max_horizontal_speed, on both sides, in many
    # directions. The firmware must keep every command whose norm (sqrt(vx^2 + vy^2), rounded) is at most the
    # limit and scale the others by limit / norm, as the same double arithmetic in Python does.
    rng = np.random.default_rng(3)
    count = 512
    controller = FlightController(f450, count, gains="spiral")
    limit = controller.settings.max_horizontal_speed
    angles = rng.uniform(-math.pi, math.pi, count)
    scales = 1.0 + rng.integers(-8, 9, count) * 2.0**-52
    scales[:4] = 1.0  # the limit itself along the axes and a diagonal
    angles[:4] = 0.0, math.pi / 2, math.pi / 4, -math.pi
    velocity = np.zeros((count, 3))
    velocity[:, 0], velocity[:, 1] = limit * scales * np.cos(angles), limit * scales * np.sin(angles)
    controller.command(Mode.VELOCITY, arm=ArmRequest.ARM, velocity=velocity)
    hover = np.tile([0.0, 0.0, 1.0], (count, 1))
    controller.step(hover, np.zeros((count, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)), np.zeros((count, 3)))
    expected = velocity[:, :2].copy()
    for row in expected:
        norm = math.sqrt(row[0] * row[0] + row[1] * row[1])
        if not norm <= limit:
            row *= limit / norm
    kept = [math.sqrt(vx * vx + vy * vy) <= limit for vx, vy in velocity[:, :2]]
    assert 0 < sum(kept) < count  # both sides of the limit are exercised
    np.testing.assert_array_equal(controller.outputs["velocity_reference"][:, :2], expected)
