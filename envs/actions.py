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

from formation_gym.envs.native._env_step import ActionWriter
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


def _describe_shape(action: object) -> object:
    """The shape of an action for an error message (per row for a list of rows; the type where NumPy gives
    no shape: ragged rows, or nesting deeper than its 64 dimensions)."""
    try:
        if isinstance(action, (list, tuple)) and action and hasattr(action[0], "shape"):
            return [np.shape(row) for row in action]
        return np.shape(action)
    except ValueError:
        return type(action).__name__


#: NumPy dtype kinds an action may hold: floats, signed and unsigned integers (not bool, complex, str, object).
_REAL_KINDS = frozenset("fiu")


def _real_array(action: object) -> np.ndarray:
    """``action`` as a C-contiguous native float64 array (a copy), for actions the writer does not read directly.

    Raises:
        ConfigError: When ``action`` does not convert to an array of real numbers: ragged rows, booleans,
            complex numbers (their imaginary part would be lost), strings (``"0.5"`` is not a number),
            integers beyond the float range or other objects.
    """
    try:
        array = np.asarray(action)
    except (TypeError, ValueError, OverflowError):
        array = _stacked_rows(action)
    if array.dtype.kind not in _REAL_KINDS:
        raise ConfigError("action", action, f"must hold real numbers, not {array.dtype} (booleans, complex "
                          "numbers and strings are refused)")
    return np.array(array, dtype=np.float64, order="C")


def _stacked_rows(action: object) -> np.ndarray:
    """A list of rows that NumPy cannot read as one array, each row read on its own and flattened: the rows
    of a formation's agents, each of any shape (``(k,)``, ``(1, k)``, a list) but all of one size, of real numbers.

    Raises:
        ConfigError: When ``action`` is not such a list (ragged rows, rows of unequal sizes, rows that are not
            real numbers, other objects).
    """
    try:
        if isinstance(action, (list, tuple)) and action:
            rows = [np.asarray(row).ravel() for row in action]
            if len({row.size for row in rows}) == 1 and all(row.dtype.kind in _REAL_KINDS for row in rows):
                return np.stack(rows)
    except (TypeError, ValueError, OverflowError):
        pass
    raise ConfigError("action", action, "must be an array of numbers (equal-length rows)")


def _hover_centred_inverse(value: np.ndarray, low: float, middle: float, high: float) -> np.ndarray:
    return np.where(value >= middle, (value - middle) / (high - middle), (value - middle) / (middle - low))


class ActionStatus(enum.IntEnum):
    """What :meth:`ActionWriter.write <formation_gym.envs.native._env_step.ActionWriter>` found (C enum in
    ``envs/native/fg_env_actions.c``)."""

    OK = 0
    NON_FINITE = 1
    OUT_OF_RANGE = 2
    WRONG_SIZE = 3
    UNSUPPORTED_BUFFER = 4


@dataclasses.dataclass(frozen=True)
class PacketField:
    """One float64 of the uplink packet written from an action component ``a`` (clipped into [-1, 1]):
    ``centre + a * (high_slope if a >= 0 else low_slope)``.

    Attributes:
        name: The packet field (``fg_command``).
        index: Element of a vector field (0 for scalars).
        source: The action component; -1 for a constant field (``centre``).
        centre: Value at a = 0, in the field's unit.
        high_slope: Change from a = 0 to a = 1.
        low_slope: Change from a = -1 to a = 0.
    """

    name: str
    index: int
    source: int
    centre: float
    high_slope: float
    low_slope: float

    @classmethod
    def symmetric(cls, name: str, index: int, source: int, scale: float) -> PacketField:
        """s(a; scale) = a * scale."""
        return cls(name, index, source, 0.0, scale, scale)

    @classmethod
    def constant(cls, name: str, index: int, value: float) -> PacketField:
        return cls(name, index, -1, value, 0.0, 0.0)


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
        self._writer = self._make_writer()

    @property
    def space(self) -> spaces.Box:
        """The action space of one vehicle: [-1, 1]^k, float32."""
        return spaces.Box(-1.0, 1.0, shape=(self.action_type.size,), dtype=np.float32)

    def command(self, action: np.ndarray, arm: ArmRequest = ArmRequest.KEEP, live: np.ndarray | None = None) -> None:
        """Check a normalised action of the N vehicles (N x k values, float32 or float64, in one array of any
        shape or a list of N rows) and write it into the controller as one fresh packet per vehicle (per live
        vehicle if ``live``, (N,) bool, is given: the others receive nothing). ``arm`` rides along in the
        packets (the envs send ARM with the first action of an episode). Components within float32 rounding
        of [-1, 1] are clipped.

        Any real numbers are accepted (Python or NumPy floats and integers, float32 or float64 buffers of
        either native byte-order spelling, e.g. a ctypes ``c_double`` array); booleans, complex numbers,
        strings (even numeric ones) and other objects are refused.

        Raises:
            NonFiniteInputError: On NaN or inf (nothing is written).
            ConfigError: On a wrong size, a non-real action or a component outside [-1, 1] (nothing is written).
        """
        code = self._writer.write(action, int(arm), live)
        if code == ActionStatus.OK:  # compared as an int: making the enum member costs more than writing
            return
        status = ActionStatus(code)
        if status is ActionStatus.UNSUPPORTED_BUFFER:
            status = ActionStatus(self._writer.write(_real_array(action), int(arm), live))
        if status is ActionStatus.OK:
            return
        if status is ActionStatus.NON_FINITE:
            raise NonFiniteInputError("action", action)
        if status is ActionStatus.WRONG_SIZE:
            count = self.controller.num_vehicles
            raise ConfigError("action", _describe_shape(action), f"must hold {count} x {self.action_type.size} values")
        if status is ActionStatus.OUT_OF_RANGE:
            raise ConfigError("action", action, "components must lie in [-1, 1] (the action space)")
        raise ConfigError("action", action, "must be an array of float32 or float64 numbers")

    def _plan(self) -> tuple[list[PacketField], tuple[np.ndarray, float] | None]:
        """The packet fields of this action type (module table) and, for THRUST_MOMENTS, the mixer
        (inverse thrust-to-wrench matrix, thrust coefficient N s^2/rad^2)."""
        kind, vehicle = self.action_type, self.vehicle
        thrust = PacketField("thrust", 0, 0, vehicle.weight, self.max_thrust - vehicle.weight, vehicle.weight)
        if kind is ActionType.ROTOR_SPEEDS:
            hover, top = vehicle.hover_rotor_speed, vehicle.airframe.max_rotor_speed
            return [PacketField("rotor_speeds", i, i, hover, top - hover, hover) for i in range(4)], None
        if kind is ActionType.THRUST_MOMENTS:
            # The affine stage gives (T, tau_x, tau_y, tau_z); the mixer turns them into the four rotor speeds.
            wrench = [PacketField("rotor_speeds", 0, 0, thrust.centre, thrust.high_slope, thrust.low_slope)]
            wrench += [PacketField.symmetric("rotor_speeds", j, j, float(self.max_moments[j - 1])) for j in range(1, 4)]
            return wrench, (self._wrench_inverse, vehicle.airframe.thrust_coefficient)
        if kind is ActionType.ATTITUDE:
            return [
                thrust, PacketField.symmetric("roll", 0, 1, self.max_tilt), PacketField.symmetric("pitch", 0, 2, self.max_tilt),
                PacketField.symmetric("yaw", 0, 3, math.pi),
            ], None
        if kind is ActionType.VELOCITY:
            fields = [PacketField.symmetric("velocity", j, j, float(self.max_speed[j])) for j in range(3)]
            return fields + [PacketField.symmetric("yaw_rate", 0, 3, self.max_yaw_rate)], None
        centre, half = self.arena.centre, self.arena.half_extent
        fields = [PacketField("position", j, j, float(centre[j]), float(half[j]), float(half[j])) for j in range(3)]
        if kind is ActionType.POSITION:
            fields += [PacketField.constant(name, j, 0.0) for name in ("velocity", "acceleration") for j in range(3)]
            yaw_source = 3
        else:
            fields += [PacketField.symmetric("velocity", j, 3 + j, float(self.max_speed[j])) for j in range(3)]
            fields += [PacketField.symmetric("acceleration", j, 6 + j, self.max_acceleration) for j in range(3)]
            yaw_source = 9
        fields += [PacketField.symmetric("yaw", 0, yaw_source, math.pi)]
        return fields + [PacketField.constant("yaw_rate", 0, 0.0), PacketField.constant("yaw_acceleration", 0, 0.0)], None

    def _make_writer(self) -> ActionWriter:
        fields, mix = self._plan()
        packets = self.controller.commands
        place = {name: packets.dtype.fields[name][1] for name in packets.dtype.names}
        return ActionWriter(
            packets.view(np.uint8), len(packets), self.action_type.size, len(fields),
            np.array([(field.source, field.centre, field.high_slope, field.low_slope) for field in fields], dtype=np.float64),
            np.array([place[field.name] + 8 * field.index for field in fields], dtype=np.float64),
            None if mix is None else (np.ascontiguousarray(mix[0], dtype=np.float64).ravel(), float(mix[1])),
            (int(self.action_type.mode), place["mode"], place["arm"], place["sequence"]),
        )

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
