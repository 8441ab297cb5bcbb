"""``formation-gym energy sweep``: mean power of level flight at constant ground speeds, flown through the firmware.

One vehicle per speed, all in one world on parallel east-going lanes
:data:`LANE_SPACING_M` apart (far beyond any wake or contact; the single-UAV
default world has no downwash anyway), flown at
:data:`~formation_gym.apps.energy.flights.HOVER_ALTITUDE` on the envs' flight
stack (:mod:`~formation_gym.apps.energy.flights`: default effects, firmware,
energy meter). A hover reference (0 m/s) always flies with them.

Each vehicle follows a trajectory-mode reference, refreshed every tick: it
accelerates at the firmware's ``max_acceleration`` to its speed and holds it.
All vehicles fly as long as the fastest needs to reach its speed, plus
``settle_s`` (the tracking transient), plus ``average_s``; the figures are means
over that last ``average_s`` (default :data:`AVERAGE_S`), tick by tick. The
measured ground speed is reported beside the commanded one, so a speed the
vehicle cannot hold shows.

The firmware's default 30 deg tilt limit (a guard on the thesis small-angle
attitude law) caps the thesis quad near 14 m/s against the world's body and
rotor drag. The sweep characterises the airframe and its power model, not the
flight settings, so it flies with the limit raised to :data:`SWEEP_MAX_TILT_DEG`.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest, Mode, load_settings

from formation_gym.apps.energy.flights import HOVER_ALTITUDE, check_status, energy_stack

#: Ground speeds flown by default, m/s.
DEFAULT_SPEEDS: tuple[float, ...] = tuple(float(speed) for speed in range(16))

#: Highest speed the sweep accepts, m/s (well past what a small quad holds level).
MAX_SPEED_MPS = 30.0

#: Lateral distance between two vehicles' lanes, m.
LANE_SPACING_M = 10.0

#: Tracking transient allowed after the fastest vehicle reaches its speed, s.
SETTLE_S = 3.0

#: Averaging window at constant speed, s.
AVERAGE_S = 5.0

#: Tilt limit the sweep flies with, deg (module docstring).
SWEEP_MAX_TILT_DEG = 45.0

#: Where the CLI writes the plot by default.
DEFAULT_PLOT = Path("formation_gym_energy_sweep.png")


@dataclasses.dataclass(frozen=True)
class SweepPoint:
    """Means over the averaging window of one vehicle flying level at one commanded speed.

    Attributes:
        speed_mps: Commanded ground speed, m/s.
        ground_speed_mps: Measured horizontal speed, m/s (the airspeed too: the default world has no wind).
        mean_power_w: Electrical power at the battery terminals, W.
        mean_current_a: Battery current, A.
        mean_tilt_rad: Angle between the body z axis and the vertical, rad.
        power_ratio: ``mean_power_w`` over the hover reference's, 1.
    """

    speed_mps: float
    ground_speed_mps: float
    mean_power_w: float
    mean_current_a: float
    mean_tilt_rad: float
    power_ratio: float


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A flown sweep.

    Attributes:
        vehicle: The vehicle's name.
        energy_model: The energy model's ``describe()`` (id, version, parameters).
        points: One per requested speed, in the order asked.
    """

    vehicle: str
    energy_model: dict[str, Any]
    points: tuple[SweepPoint, ...]

    def records(self) -> list[dict[str, Any]]:
        """The CLI's JSON lines: vehicle and model ids, then each point's fields."""
        ids = {"vehicle": self.vehicle, "model": self.energy_model["id"], "model_version": self.energy_model["version"]}
        return [{**ids, **dataclasses.asdict(point)} for point in self.points]


def parse_speeds(text: str) -> tuple[float, ...]:
    """Speeds from a comma-separated list, e.g. ``"0,2.5,5"``, m/s.

    Raises:
        ConfigError: On an empty list, a non-number, or a speed outside [0, :data:`MAX_SPEED_MPS`].
    """
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ConfigError("speeds", text, "must be a comma-separated list of speeds in m/s, e.g. 0,5,10")
    try:
        speeds = tuple(float(item) for item in items)
    except ValueError:
        raise ConfigError("speeds", text, "must be a comma-separated list of numbers (m/s)") from None
    return check_speeds(speeds)


def check_speeds(speeds: Sequence[float]) -> tuple[float, ...]:
    """``speeds`` as floats, each finite and in [0, :data:`MAX_SPEED_MPS`] m/s.

    Raises:
        ConfigError: On an empty sequence or a speed out of range.
    """
    if len(speeds) == 0:
        raise ConfigError("speeds", speeds, "must name at least one speed")
    for speed in speeds:
        if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0.0 <= speed <= MAX_SPEED_MPS:
            raise ConfigError("speeds", speed, f"each speed must be a number in [0, {MAX_SPEED_MPS}] m/s")
    return tuple(float(speed) for speed in speeds)


def _along_track(time_s: float, speeds: np.ndarray, acceleration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distance (m), speed (m/s) and acceleration (m/s^2) along the lane at ``time_s`` of each vehicle's
    reference: constant ``acceleration`` up to its speed, then constant speed."""
    ramp_s = speeds / acceleration
    ramping = time_s < ramp_s
    distance = np.where(ramping, 0.5 * acceleration * time_s**2, speeds * (time_s - 0.5 * ramp_s))
    return distance, np.where(ramping, acceleration * time_s, speeds), np.where(ramping, acceleration, 0.0)


def fly_sweep(
    vehicle: str,
    model_id: str,
    speeds: Sequence[float] = DEFAULT_SPEEDS,
    *,
    backend: str = "pybullet",
    settle_s: float = SETTLE_S,
    average_s: float = AVERAGE_S,
) -> Sweep:
    """Fly the sweep (module docstring).

    Args:
        vehicle: Vehicle name or YAML path.
        model_id: Energy model id.
        speeds: Commanded ground speeds, m/s.
        backend: Physics backend name.
        settle_s: Transient after the last vehicle reaches its speed, s (> 0).
        average_s: Averaging window, s (> 0).

    Returns:
        The sweep: one point per entry of ``speeds``, in that order.

    Raises:
        ConfigError: On bad speeds or durations.
        FormationGymError: When a firmware refuses an input or a vehicle crashes.
    """
    requested = check_speeds(speeds)
    for name, value in (("settle_s", settle_s), ("average_s", average_s)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < value < math.inf:
            raise ConfigError(name, value, "must be a finite number of seconds > 0")
    flown = np.array(sorted(set(requested) | {0.0}))
    count = len(flown)
    starts = np.column_stack([np.zeros(count), LANE_SPACING_M * np.arange(count), np.full(count, HOVER_ALTITUDE)])
    settings = dataclasses.replace(load_settings(), max_tilt=math.radians(SWEEP_MAX_TILT_DEG))
    stack = energy_stack(vehicle, model_id, starts, backend=backend, settings=settings)
    try:
        controller, meter, dt = stack.controller, stack.meter, stack.dt
        acceleration = controller.settings.max_acceleration
        total_ticks = round((flown[-1] / acceleration + settle_s + average_s) / dt)
        average_ticks = round(average_s / dt)
        position, velocity, reference_acceleration = starts.copy(), np.zeros((count, 3)), np.zeros((count, 3))
        sums = np.zeros((4, count))  # power, current, tilt, ground speed
        for tick in range(total_ticks):
            distance, velocity[:, 0], reference_acceleration[:, 0] = _along_track(tick * dt, flown, acceleration)
            position[:, 0] = starts[:, 0] + distance
            controller.command(
                Mode.TRAJECTORY, arm=ArmRequest.ARM if tick == 0 else ArmRequest.KEEP, position=position,
                velocity=velocity, acceleration=reference_acceleration, yaw=0.0, yaw_rate=0.0, yaw_acceleration=0.0,
            )
            stack.run(1)
            check_status(stack, tick)
            if tick >= total_ticks - average_ticks:
                states = stack.states
                quaternion = states.quaternion
                cos_tilt = 1.0 - 2.0 * (quaternion[:, 0] ** 2 + quaternion[:, 1] ** 2)
                sums += (meter.power_w, meter.current_a, np.arccos(np.clip(cos_tilt, -1.0, 1.0)),
                         np.hypot(states.velocity[:, 0], states.velocity[:, 1]))
        energy = meter.describe()["model"]
        name = stack.vehicle.name
    finally:
        stack.close()
    power, current, tilt, ground_speed = sums / average_ticks
    hover_power = power[0]
    index = {speed: i for i, speed in enumerate(flown)}
    points = tuple(
        SweepPoint(
            speed_mps=speed, ground_speed_mps=float(ground_speed[i]), mean_power_w=float(power[i]),
            mean_current_a=float(current[i]), mean_tilt_rad=float(tilt[i]), power_ratio=float(power[i] / hover_power),
        )
        for speed, i in ((speed, index[speed]) for speed in requested)
    )
    return Sweep(vehicle=name, energy_model=energy, points=points)


def plot_sweep(sweep: Sweep, path: str | Path) -> Path:
    """Write power ratio against ground speed to ``path`` (PNG, or any matplotlib format by suffix); returns it."""
    import matplotlib

    matplotlib.use("Agg")  # headless: files, never windows
    import matplotlib.pyplot as plt

    path = Path(path)
    ordered = sorted(sweep.points, key=lambda point: point.ground_speed_mps)
    figure, axes = plt.subplots(figsize=(7, 4.5))
    axes.axhline(1.0, color="grey", linestyle="--", linewidth=1, label="hover power")
    axes.plot([point.ground_speed_mps for point in ordered], [point.power_ratio for point in ordered], "o-",
              label=f"{sweep.vehicle}, {sweep.energy_model['id']} model (flown, level, no wind)")
    axes.set_xlabel("ground speed = airspeed (m/s)")
    axes.set_ylabel("mean electrical power / hover power (1)")
    axes.set_title("Level-flight power sweep")
    axes.grid(True, alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def main(args: argparse.Namespace) -> int:
    """CLI entry: ``args.vehicle``, ``args.model``, ``args.speeds`` (text, ``None``: :data:`DEFAULT_SPEEDS`) and
    ``args.plot`` (``None``: :data:`DEFAULT_PLOT`); prints one JSON line per speed, then writes the plot."""
    speeds = DEFAULT_SPEEDS if args.speeds is None else parse_speeds(args.speeds)
    sweep = fly_sweep(args.vehicle, args.model, speeds)
    for record in sweep.records():
        print(json.dumps(record))
    plot_sweep(sweep, DEFAULT_PLOT if args.plot is None else args.plot)
    return 0
