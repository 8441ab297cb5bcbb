"""ctypes mirrors of the firmware ABI (``firmware/src/fg_types.h``, and the state blob of ``fg_state.h``),
one table per enum.

Every Structure here matches its C struct field for field; the loader
(:mod:`formation_gym.firmware.library`) refuses a library whose
``fg_abi_version()`` or struct sizes differ, and a test parses the C header to
check that each enum below has the same names and values as its C twin.
Units are SI; frames world ENU and body FLU; quaternions [x, y, z, w] body->world.
"""

from __future__ import annotations

import ctypes
import enum
import functools

import numpy as np

#: Must equal FG_ABI_VERSION in fg_types.h.
ABI_VERSION = 2

#: FG_MISSION_CAPACITY: waypoints an on-board mission holds.
MISSION_CAPACITY = 64


class Mode(enum.IntEnum):
    """fg_mode: the flight modes (thesis ch. 5), command.mode and output.mode."""

    DIRECT_MOTORS = 0
    ATTITUDE = 1
    ALTITUDE_HOLD = 2
    POSITION_HOLD = 3
    VELOCITY = 4
    TRAJECTORY = 5
    MISSION = 6
    RETURN_TO_HOME = 7


class ArmRequest(enum.IntEnum):
    """fg_arm_request: command.arm, applied when the command is fresh."""

    KEEP = 0
    ARM = 1
    DISARM = 2


class RthPhase(enum.IntEnum):
    """fg_rth_phase: output.rth_phase."""

    INACTIVE = 0
    CLIMB = 1
    CRUISE = 2
    DESCEND = 3
    LAND = 4
    DONE = 5


class Status(enum.IntFlag):
    """fg_status_flag: bits of output.status."""

    STATE_INVALID = 1 << 0
    COMMAND_INVALID = 1 << 1
    NOT_INITIALISED = 1 << 2
    SATURATED = 1 << 3
    TILT_LIMITED = 1 << 4
    ARMED = 1 << 5
    LANDED = 1 << 6
    CRASHED = 1 << 7
    FAILSAFE = 1 << 8
    MISSION_COMPLETE = 1 << 9
    RTH_COMPLETE = 1 << 10
    ARM_REJECTED = 1 << 11


#: Bits that mean an input was refused (FG_STATUS_ERROR_MASK).
ERROR_STATUS = Status.STATE_INVALID | Status.COMMAND_INVALID | Status.NOT_INITIALISED


class Result(enum.IntEnum):
    """fg_result: return codes of the calls other than fg_step."""

    OK = 0
    ERR_NULL = 1
    ERR_PARAMS = 2
    ERR_NOT_INITIALISED = 3
    ERR_SIZE = 4
    ERR_BLOB = 5
    ERR_MISSION = 6


class ParamField(enum.IntEnum):
    """fg_param_field: which fg_params field fg_params_first_invalid names (FG_PARAM_<NAME>)."""

    NONE = -1
    DT = 0
    MASS = 1
    GRAVITY = 2
    INERTIA = 3
    THRUST_COEFFICIENT = 4
    MIN_ROTOR_SPEED = 5
    MAX_ROTOR_SPEED = 6
    THRUST_TO_WRENCH = 7
    KP_POSITION = 8
    KD_POSITION = 9
    KP_ATTITUDE = 10
    KD_ATTITUDE = 11
    MAX_TILT = 12
    MAX_HORIZONTAL_SPEED = 13
    MAX_VERTICAL_SPEED = 14
    MAX_ACCELERATION = 15
    MAX_YAW_RATE = 16
    RTH_CLIMB_HEIGHT = 17
    RTH_SPEED = 18
    LAND_START_HEIGHT = 19
    LAND_SPEED = 20
    FAILSAFE_TIMEOUT = 21
    LANDED_SPEED = 22
    LANDED_THRUST_RATIO = 23
    LANDED_TIME = 24
    CRASH_TILT = 25
    CRASH_TIME = 26
    ARM_MAX_TILT = 27
    PACKET_PERIOD = 28


class StateField(enum.IntEnum):
    """fg_state_field: which fg_state field fg_state_first_invalid names (FG_STATE_<NAME>).

    :attr:`field` is its dotted path in :class:`State`, e.g. ``"mission.index"``.
    """

    NONE = -1
    ABI_VERSION = 0
    MODE = 1
    ARMED = 2
    FAILSAFE = 3
    COMMAND = 4
    REFERENCE_POSITION = 5
    REFERENCE_VELOCITY = 6
    REFERENCE_ACCELERATION = 7
    REFERENCE_YAW = 8
    REFERENCE_YAW_RATE = 9
    REFERENCE_YAW_ACCELERATION = 10
    PATH_START = 11
    PATH_DIRECTION = 12
    PATH_LENGTH = 13
    PATH_DISTANCE = 14
    PATH_SPEED = 15
    PATH_CRUISE_SPEED = 16
    MISSION_COUNT = 17
    MISSION_INDEX = 18
    MISSION_COMPLETE = 19
    MISSION_ACCEPTANCE_RADIUS = 20
    MISSION_WAYPOINTS = 21
    MISSION_RESERVED = 22
    RTH_HOME = 23
    RTH_HOME_YAW = 24
    RTH_CRUISE_ALTITUDE = 25
    RTH_YAW = 26
    RTH_PHASE = 27
    RTH_RESERVED = 28
    LINK_HAS_SEQUENCE = 29
    DETECTOR_LANDED = 30
    DETECTOR_CRASHED = 31
    LAST_OUTPUT_ROTOR_SPEEDS = 32
    LAST_OUTPUT_THRUST = 33
    LAST_OUTPUT_MOMENTS = 34
    LAST_OUTPUT_EULER = 35
    LAST_OUTPUT_POSITION_REFERENCE = 36
    LAST_OUTPUT_VELOCITY_REFERENCE = 37
    LAST_OUTPUT_YAW_REFERENCE = 38
    LAST_OUTPUT_TIME = 39
    LAST_OUTPUT_STATUS = 40
    LAST_OUTPUT_MODE = 41
    LAST_OUTPUT_RTH_PHASE = 42
    LAST_OUTPUT_MISSION_INDEX = 43

    @property
    def field(self) -> str:
        """The dotted attribute path in :class:`State` (``"mission.index"``, ``"mode"``)."""
        name = self.name.lower()
        for part, ctype in State._fields_:
            if issubclass(ctype, ctypes.Structure) and name.startswith(f"{part}_"):
                return f"{part}.{name[len(part) + 1:]}"
        return name


def _vec(n: int) -> type[ctypes.Array]:
    return ctypes.c_double * n


class Params(ctypes.Structure):
    """fg_params: fixed for an instance's life (see fg_types.h for each field's unit)."""

    _fields_ = [
        ("dt", ctypes.c_double),
        ("mass", ctypes.c_double),
        ("gravity", ctypes.c_double),
        ("inertia", _vec(3)),
        ("thrust_coefficient", ctypes.c_double),
        ("min_rotor_speed", ctypes.c_double),
        ("max_rotor_speed", ctypes.c_double),
        ("thrust_to_wrench", _vec(16)),
        ("kp_position", _vec(3)),
        ("kd_position", _vec(3)),
        ("kp_attitude", _vec(3)),
        ("kd_attitude", _vec(3)),
        ("max_tilt", ctypes.c_double),
        ("max_horizontal_speed", ctypes.c_double),
        ("max_vertical_speed", ctypes.c_double),
        ("max_acceleration", ctypes.c_double),
        ("max_yaw_rate", ctypes.c_double),
        ("rth_climb_height", ctypes.c_double),
        ("rth_speed", ctypes.c_double),
        ("land_start_height", ctypes.c_double),
        ("land_speed", ctypes.c_double),
        ("failsafe_timeout", ctypes.c_double),
        ("landed_speed", ctypes.c_double),
        ("landed_thrust_ratio", ctypes.c_double),
        ("landed_time", ctypes.c_double),
        ("crash_tilt", ctypes.c_double),
        ("crash_time", ctypes.c_double),
        ("arm_max_tilt", ctypes.c_double),
        ("packet_period", ctypes.c_double),
    ]


class VehicleState(ctypes.Structure):
    """fg_vehicle_state: position m, velocity m/s (world ENU), quaternion [x,y,z,w], body rates rad/s (FLU)."""

    _fields_ = [
        ("position", _vec(3)),
        ("velocity", _vec(3)),
        ("quaternion", _vec(4)),
        ("body_rates", _vec(3)),
    ]


class Command(ctypes.Structure):
    """fg_command: one uplink packet (fresh when its sequence changes)."""

    _fields_ = [
        ("position", _vec(3)),
        ("velocity", _vec(3)),
        ("acceleration", _vec(3)),
        ("yaw", ctypes.c_double),
        ("yaw_rate", ctypes.c_double),
        ("yaw_acceleration", ctypes.c_double),
        ("thrust", ctypes.c_double),
        ("roll", ctypes.c_double),
        ("pitch", ctypes.c_double),
        ("rotor_speeds", _vec(4)),
        ("sequence", ctypes.c_uint32),
        ("mode", ctypes.c_int32),
        ("arm", ctypes.c_int32),
    ]


class Output(ctypes.Structure):
    """fg_output: rotor speed commands rad/s, the commanded wrench, references and status."""

    _fields_ = [
        ("rotor_speeds", _vec(4)),
        ("thrust", ctypes.c_double),
        ("moments", _vec(3)),
        ("euler", _vec(3)),
        ("position_reference", _vec(3)),
        ("velocity_reference", _vec(3)),
        ("yaw_reference", ctypes.c_double),
        ("time", ctypes.c_double),
        ("status", ctypes.c_uint32),
        ("mode", ctypes.c_int32),
        ("rth_phase", ctypes.c_int32),
        ("mission_index", ctypes.c_int32),
    ]


class Waypoint(ctypes.Structure):
    """fg_waypoint: position m (world ENU), yaw rad, cruise speed of the leg to it m/s."""

    _fields_ = [
        ("position", _vec(3)),
        ("yaw", ctypes.c_double),
        ("speed", ctypes.c_double),
    ]


class Batch(ctypes.Structure):
    """fg_batch: n instances and the addresses of their command and output arrays (owned by the
    :class:`~formation_gym.firmware.FlightController`), and the state-row stride in doubles."""

    _fields_ = [
        ("n", ctypes.c_int32),
        ("instances", ctypes.c_void_p),
        ("commands", ctypes.c_void_p),
        ("outputs", ctypes.c_void_p),
        ("row_stride", ctypes.c_ssize_t),
    ]


class Reference(ctypes.Structure):
    """fg_reference: what the position loops track; world ENU m, m/s, m/s^2; yaw rad, rad/s, rad/s^2."""

    _fields_ = [
        ("position", _vec(3)),
        ("velocity", _vec(3)),
        ("acceleration", _vec(3)),
        ("yaw", ctypes.c_double),
        ("yaw_rate", ctypes.c_double),
        ("yaw_acceleration", ctypes.c_double),
    ]


class Path(ctypes.Structure):
    """fg_path: the current straight mission/RTH leg (world ENU m; unit direction; m along it, m/s)."""

    _fields_ = [
        ("start", _vec(3)),
        ("direction", _vec(3)),
        ("length", ctypes.c_double),
        ("distance", ctypes.c_double),
        ("speed", ctypes.c_double),
        ("cruise_speed", ctypes.c_double),
    ]


class Mission(ctypes.Structure):
    """fg_mission: the on-board waypoint list, its acceptance radius m, and progress."""

    _fields_ = [
        ("waypoints", Waypoint * MISSION_CAPACITY),
        ("acceptance_radius", ctypes.c_double),
        ("count", ctypes.c_int32),
        ("index", ctypes.c_int32),
        ("complete", ctypes.c_int32),
        ("reserved", ctypes.c_int32),
    ]


class Rth(ctypes.Structure):
    """fg_rth: home (world ENU m, yaw rad), cruise altitude m, held yaw rad, phase (:class:`RthPhase`)."""

    _fields_ = [
        ("home", _vec(3)),
        ("home_yaw", ctypes.c_double),
        ("cruise_altitude", ctypes.c_double),
        ("yaw", ctypes.c_double),
        ("phase", ctypes.c_int32),
        ("reserved", ctypes.c_int32),
    ]


class Link(ctypes.Structure):
    """fg_link: the uplink watchdog (steps since the last fresh packet, its sequence)."""

    _fields_ = [
        ("ticks_since_fresh", ctypes.c_uint64),
        ("last_sequence", ctypes.c_uint32),
        ("has_sequence", ctypes.c_int32),
    ]


class Detector(ctypes.Structure):
    """fg_detector: landed / crashed detection (consecutive steps, flags)."""

    _fields_ = [
        ("landed_ticks", ctypes.c_uint32),
        ("crash_ticks", ctypes.c_uint32),
        ("landed", ctypes.c_int32),
        ("crashed", ctypes.c_int32),
    ]


class State(ctypes.Structure):
    """fg_state (``fg_state.h``): the save/restore blob of one instance, field for field.

    ``State.from_buffer_copy(FlightController.save_state(i))`` reads a blob; the firmware checks
    every field before it restores one (:class:`StateField`, ``firmware/README.md``).
    """

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("abi_version", ctypes.c_uint32),
        ("mode", ctypes.c_int32),
        ("armed", ctypes.c_int32),
        ("failsafe", ctypes.c_int32),
        ("command", Command),
        ("reference", Reference),
        ("path", Path),
        ("mission", Mission),
        ("rth", Rth),
        ("link", Link),
        ("detector", Detector),
        ("last_output", Output),
    ]


def _plain(value: object) -> object:
    """A ctypes value as plain Python: arrays as lists, structures as {field: value} dicts."""
    if isinstance(value, ctypes.Array):
        return [_plain(item) for item in value]
    if isinstance(value, ctypes.Structure):
        return {name: _plain(getattr(value, name)) for name, _ in value._fields_}
    return value


def state_field_value(state: State, field: StateField) -> object:
    """The value of ``field`` in ``state`` as plain Python (for mission.waypoints, the first count items)."""
    value = functools.reduce(getattr, field.field.split("."), state)
    if field is StateField.MISSION_WAYPOINTS:
        return _plain(value)[: state.mission.count]
    return _plain(value)


#: Mirror struct -> name of the C function reporting its size (every Structure above that crosses the boundary
#: by itself; Reference, Path, Mission, Rth, Link and Detector are checked as parts of State).
MIRRORED_STRUCTS: dict[type[ctypes.Structure], str] = {
    State: "fg_state_size",
    Params: "fg_params_size",
    VehicleState: "fg_vehicle_state_size",
    Command: "fg_command_size",
    Output: "fg_output_size",
    Waypoint: "fg_waypoint_size",
    Batch: "fg_batch_size",
}


def numpy_dtype(struct: type[ctypes.Structure]) -> np.dtype:
    """A NumPy structured dtype with the exact offsets and size of ``struct``.

    Arrays of it can be handed to C by address: element i is the C struct i.
    """
    names, formats, offsets = [], [], []
    for name, ctype in struct._fields_:
        if issubclass(ctype, ctypes.Array):
            formats.append((np.dtype(ctype._type_), (ctype._length_,)))
        else:
            formats.append(np.dtype(ctype))
        names.append(name)
        offsets.append(getattr(struct, name).offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": ctypes.sizeof(struct)})
