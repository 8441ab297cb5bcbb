"""Action types of the single-UAV and formation tasks, and how a normalised action becomes a command.

Every action is a float vector in [-1, 1]^k (the Gymnasium convention for
continuous control), scaled as in the table below. Rotor speeds and
collective thrust + moments drive the rotors directly (through the
firmware's DIRECT_MOTORS mode, so arming, status flags and crash detection
still run on board); the other types are setpoints of the firmware's modes.

Piecewise-linear "hover-centred" scaling h(a; lo, mid, hi): a = -1 -> lo,
a = 0 -> mid, a = +1 -> hi. Symmetric scaling s(a; m): a * m.

================  ==  =====================================================  ==================
type              k   components and scaling                                 firmware mode
================  ==  =====================================================  ==================
ROTOR_SPEEDS      4   w_i = h(a_i; 0, w_hover, w_max) rad/s                  DIRECT_MOTORS
THRUST_MOMENTS    4   T = h(a_0; 0, m g, T_max) N; tau_x, tau_y, tau_z =      DIRECT_MOTORS
                      s(a_j; tau_max_j) N*m, mixed by the inverse of the
                      vehicle's thrust-to-wrench matrix (thrusts clipped >= 0)
ATTITUDE          4   T = h(a_0; 0, m g, T_max) N; roll, pitch =              ATTITUDE
                      s(a; max_tilt) rad; yaw = s(a_3; pi) rad
VELOCITY          4   v_x, v_y = s(a; v_xy_max), v_z = s(a; v_z_max) m/s;     VELOCITY
                      yaw rate = s(a_3; yaw_rate_max) rad/s
POSITION          4   p = centre + s(a; half_extent) m (the task's arena);    TRAJECTORY
                      yaw = s(a_3; pi) rad                                    (v = a = 0)
TRAJECTORY        10  p as POSITION; v = s(a; v_max) m/s; acc =               TRAJECTORY
                      s(a; a_max) m/s^2; yaw = s(a_9; pi) rad
================  ==  =====================================================  ==================

tau_max for roll and pitch is the moment of one rotor at full thrust on its
arm (l T_max / 4); for yaw the reaction of two rotors at full thrust
(2 (k_M/k_F) T_max / 4). The limits v, a, tilt and yaw rate come from the
firmware's flight settings.
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np
from gymnasium import spaces

from formation_gym.errors import ConfigError, NonFiniteInputError
from formation_gym.firmware import ArmRequest, FlightController, Mode
from formation_gym.vehicles import VehicleParams


class ActionType(enum.Enum):
    """How an agent commands its vehicle (see the module table)."""

    ROTOR_SPEEDS = "rotor_speeds"
    THRUST_MOMENTS = "thrust_moments"
    ATTITUDE = "attitude"
    VELOCITY = "velocity"
    POSITION = "position"
    TRAJECTORY = "trajectory"

    @property
    def size(self) -> int:
        return 10 if self is ActionType.TRAJECTORY else 4

    @property
    def mode(self) -> Mode:
        """The firmware mode this action type commands."""
        return _MODES[self]


_MODES = {
    ActionType.ROTOR_SPEEDS: Mode.DIRECT_MOTORS,
    ActionType.THRUST_MOMENTS: Mode.DIRECT_MOTORS,
    ActionType.ATTITUDE: Mode.ATTITUDE,
    ActionType.VELOCITY: Mode.VELOCITY,
    ActionType.POSITION: Mode.TRAJECTORY,
    ActionType.TRAJECTORY: Mode.TRAJECTORY,
}


def _hover_centred(action: np.ndarray, low: float, middle: float, high: float) -> np.ndarray:
    return np.where(action >= 0.0, middle + action * (high - middle), middle + action * (middle - low))


def _hover_centred_inverse(value: np.ndarray, low: float, middle: float, high: float) -> np.ndarray:
    return np.where(value >= middle, (value - middle) / (high - middle), (value - middle) / (middle - low))


@dataclasses.dataclass(frozen=True)
class Arena:
    """Axis-aligned box the POSITION and TRAJECTORY actions address, world ENU, m."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (np.asarray(self.lower) + np.asarray(self.upper))

    @property
    def half_extent(self) -> np.ndarray:
        return 0.5 * (np.asarray(self.upper) - np.asarray(self.lower))


class ActionCodec:
    """Turns normalised actions of N vehicles into firmware commands (and physical commands back).

    Args:
        action_type: The action type.
        vehicle: Airframe (hover speed, thrust and moment limits).
        controller: The flight controller to command (its settings give the limits).
        arena: Box addressed by position actions.
    """

    def __init__(self, action_type: ActionType, vehicle: VehicleParams, controller: FlightController, arena: Arena) -> None:
        self.action_type = action_type
        self.vehicle = vehicle
        self.controller = controller
        self.arena = arena
        settings = controller.settings
        frame = vehicle.airframe
        self.max_thrust = vehicle.max_total_thrust
        per_rotor = self.max_thrust / 4.0
        self.max_moments = np.array(
            [frame.arm_length * per_rotor, frame.arm_length * per_rotor, 2.0 * frame.torque_to_thrust_ratio * per_rotor]
        )
        self.max_speed = np.array([settings.max_horizontal_speed] * 2 + [settings.max_vertical_speed])
        self.max_acceleration = settings.max_acceleration
        self.max_tilt = settings.max_tilt
        self.max_yaw_rate = settings.max_yaw_rate
        self._wrench_inverse = np.linalg.inv(vehicle.thrust_to_wrench)

    @property
    def space(self) -> spaces.Box:
        """The action space of one vehicle: [-1, 1]^k, float32."""
        return spaces.Box(-1.0, 1.0, shape=(self.action_type.size,), dtype=np.float32)

    def validate(self, action: np.ndarray, count: int) -> np.ndarray:
        """``action`` as a float64 (count, k) array.

        Raises:
            NonFiniteInputError: On NaN or inf.
            ConfigError: On a wrong shape or a component outside [-1, 1] (beyond float32 rounding).
        """
        array = np.asarray(action, dtype=np.float64)
        if array.size != count * self.action_type.size:
            raise ConfigError("action", np.shape(action), f"must hold {count} x {self.action_type.size} values")
        array = array.reshape(count, self.action_type.size)
        values = array.ravel().tolist()  # Python's min, max and sum beat NumPy's dispatch on a few values
        low, high = min(values), max(values)
        if low >= -1.0 and high <= 1.0 and not math.isnan(sum(values)):  # min and max may step over a NaN
            return array
        if not np.isfinite(array).all():
            raise NonFiniteInputError("action", action)
        if low < -1.0 - 1e-6 or high > 1.0 + 1e-6:
            raise ConfigError("action", action, "components must lie in [-1, 1] (the action space)")
        return np.clip(array, -1.0, 1.0)

    def apply(self, action: np.ndarray, arm: ArmRequest = ArmRequest.KEEP) -> None:
        """Write the commands for a validated (N, k) action into the controller (one fresh packet each).

        ``arm`` rides along in the packet (the env sends ARM with the first action of an episode).
        """
        kind, fc = self.action_type, self.controller
        if kind is ActionType.ROTOR_SPEEDS:
            speeds = _hover_centred(action, 0.0, self.vehicle.hover_rotor_speed, self.vehicle.airframe.max_rotor_speed)
            fc.command(Mode.DIRECT_MOTORS, arm=arm, rotor_speeds=speeds)
        elif kind is ActionType.THRUST_MOMENTS:
            speeds = self.mix(self.thrust(action[:, 0]), action[:, 1:4] * self.max_moments)
            fc.command(Mode.DIRECT_MOTORS, arm=arm, rotor_speeds=speeds)
        elif kind is ActionType.ATTITUDE:
            fc.command(
                Mode.ATTITUDE, arm=arm, thrust=self.thrust(action[:, 0]), roll=action[:, 1] * self.max_tilt,
                pitch=action[:, 2] * self.max_tilt, yaw=action[:, 3] * math.pi,
            )
        elif kind is ActionType.VELOCITY:
            fc.command(
                Mode.VELOCITY, arm=arm, velocity=action[:, 0:3] * self.max_speed, yaw_rate=action[:, 3] * self.max_yaw_rate
            )
        else:
            position = self.arena.centre + action[:, 0:3] * self.arena.half_extent
            if kind is ActionType.POSITION:
                velocity, acceleration, yaw = np.zeros_like(position), np.zeros_like(position), action[:, 3]
            else:
                velocity = action[:, 3:6] * self.max_speed
                acceleration = action[:, 6:9] * self.max_acceleration
                yaw = action[:, 9]
            fc.command(
                Mode.TRAJECTORY, arm=arm, position=position, velocity=velocity, acceleration=acceleration,
                yaw=yaw * math.pi, yaw_rate=np.zeros(len(position)), yaw_acceleration=np.zeros(len(position)),
            )

    def thrust(self, component: np.ndarray) -> np.ndarray:
        """Collective thrust, N, from its normalised component."""
        return _hover_centred(component, 0.0, self.vehicle.weight, self.max_thrust)

    def mix(self, thrust: np.ndarray, moments: np.ndarray) -> np.ndarray:
        """Rotor speeds (N, 4) rad/s for collective thrust (N,) N and body moments (N, 3) N*m."""
        wrench = np.column_stack([thrust, moments])
        rotor_thrusts = np.clip(wrench @ self._wrench_inverse.T, 0.0, None)
        return np.sqrt(rotor_thrusts / self.vehicle.airframe.thrust_coefficient)

    def encode_trajectory(self, position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """The normalised TRAJECTORY action (N, 10) for a physical reference (what planners feed).

        Components beyond the limits are clipped to [-1, 1].
        """
        normalised = np.column_stack(
            [
                (np.atleast_2d(position) - self.arena.centre) / self.arena.half_extent,
                np.atleast_2d(velocity) / self.max_speed,
                np.atleast_2d(acceleration) / self.max_acceleration,
                np.atleast_1d(yaw) / math.pi,
            ]
        )
        return np.clip(normalised, -1.0, 1.0).astype(np.float32)

    def encode_rotor_speeds(self, speeds: np.ndarray) -> np.ndarray:
        """The normalised ROTOR_SPEEDS action for rotor speeds (N, 4) rad/s."""
        frame = self.vehicle.airframe
        return np.clip(_hover_centred_inverse(np.asarray(speeds), 0.0, self.vehicle.hover_rotor_speed, frame.max_rotor_speed), -1, 1).astype(np.float32)
