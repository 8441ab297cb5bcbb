"""The typed Python side of the firmware: N controller instances stepped in one C call.

>>> import numpy as np
>>> from formation_gym.vehicles import load_vehicle
>>> from formation_gym.firmware import FlightController, Mode, ArmRequest, Status
>>> fc = FlightController(load_vehicle(), num_vehicles=2)
>>> fc.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
>>> position = np.zeros((2, 3)); velocity = np.zeros((2, 3)); rates = np.zeros((2, 3))
>>> quaternion = np.tile([0.0, 0.0, 0.0, 1.0], (2, 1))
>>> status = fc.step(position, velocity, quaternion, rates)
>>> bool(status[0] & Status.ARMED), fc.rotor_speeds.shape
(True, (2, 4))

All arrays are float64. Positions m and velocities m/s in world ENU;
quaternions [x, y, z, w] body->world; body rates rad/s in body FLU; rotor
speed commands rad/s (rotor numbering: formation_gym.vehicles.params).
"""

from __future__ import annotations

import ctypes
import dataclasses
import numbers
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from formation_gym.errors import ConfigError, FirmwareError, FirmwareStateError
from formation_gym.firmware import abi
from formation_gym.firmware.library import load_library
from formation_gym.firmware.settings import ControllerGains, FlightSettings, GainSet, load_gains, load_settings
from formation_gym.vehicles import GRAVITY, VehicleParams

VEHICLE_STATE_DTYPE = abi.numpy_dtype(abi.VehicleState)
COMMAND_DTYPE = abi.numpy_dtype(abi.Command)

#: ``vehicles`` meaning all of them; and one sequence step (uint32: it wraps at 2**32).
EVERY_VEHICLE = slice(None)
SEQUENCE_STEP = np.uint32(1)
#: Range of the packet's int32 fields (mode, arm).
INT32_MIN, INT32_MAX = int(np.iinfo(np.int32).min), int(np.iinfo(np.int32).max)
OUTPUT_DTYPE = abi.numpy_dtype(abi.Output)


class EstimatedState(Protocol):
    """What the firmware reads each step (the world's VehicleStates satisfies it). Shapes (N, 3) / (N, 4)."""

    position: np.ndarray
    velocity: np.ndarray
    quaternion: np.ndarray
    body_rates: np.ndarray


@dataclasses.dataclass(frozen=True)
class MissionItem:
    """One waypoint: position m (world ENU), yaw rad, cruise speed m/s of the leg that ends here."""

    position: tuple[float, float, float]
    yaw: float
    speed: float


def build_params(vehicle: VehicleParams, gains: ControllerGains, settings: FlightSettings) -> abi.Params:
    """The C parameter struct for one vehicle.

    Raises:
        ConfigError: The firmware rejects a field (named as in fg_params).
    """
    frame = vehicle.airframe
    params = abi.Params(
        dt=settings.dt,
        mass=frame.mass,
        gravity=GRAVITY,
        thrust_coefficient=frame.thrust_coefficient,
        min_rotor_speed=frame.min_rotor_speed,
        max_rotor_speed=frame.max_rotor_speed,
    )
    params.inertia[:] = frame.inertia
    params.thrust_to_wrench[:] = [float(x) for x in np.asarray(vehicle.thrust_to_wrench).ravel()]
    params.kp_position[:] = (gains.kp_x, gains.kp_y, gains.kp_z)
    params.kd_position[:] = (gains.kd_x, gains.kd_y, gains.kd_z)
    params.kp_attitude[:] = (gains.kp_roll, gains.kp_pitch, gains.kp_yaw)
    params.kd_attitude[:] = (gains.kd_roll, gains.kd_pitch, gains.kd_yaw)
    for field in dataclasses.fields(settings):
        if field.name not in ("name", "dt"):
            setattr(params, field.name, getattr(settings, field.name))
    bad = abi.ParamField(load_library().fg_params_first_invalid(ctypes.byref(params)))
    if bad is not abi.ParamField.NONE:
        name = bad.name.lower()
        value = getattr(params, name)
        raise ConfigError(f"firmware.{name}", value if isinstance(value, float) else list(value),
                          "rejected by the firmware (see fg_validate_params in firmware/src/fg_validate.h)",
                          f"{vehicle.name} + gains {gains.name} + settings {settings.name}")
    return params


class FlightController:
    """N independent firmware instances with one batched ``fg_step_batch`` call per tick.

    The instances, state, command and output arrays are allocated once; a step
    copies the estimated states into the C array, makes one ctypes call, and
    returns a view of the status words (no allocation per call beyond the
    four array copies).

    Args:
        vehicle: The airframe (mass, inertia, rotor layout and limits).
        num_vehicles: N, the number of instances.
        gains: A gain set (thesis Table 4.2 "line" by default) or its name/path.
        settings: Flight settings or their name/path.

    Attributes:
        commands: (N,) structured array (dtype :data:`COMMAND_DTYPE`), the next uplink packets.
        outputs: (N,) structured array (dtype :data:`OUTPUT_DTYPE`), written by :meth:`step`.
    """

    def __init__(
        self,
        vehicle: VehicleParams,
        num_vehicles: int = 1,
        *,
        gains: ControllerGains | GainSet | str = GainSet.LINE,
        settings: FlightSettings | str = "default",
    ) -> None:
        if isinstance(num_vehicles, bool) or not isinstance(num_vehicles, int) or num_vehicles < 1:
            raise ConfigError("num_vehicles", num_vehicles, "must be an int >= 1")
        self.vehicle = vehicle
        self.gains = gains if isinstance(gains, ControllerGains) else load_gains(gains)
        self.settings = settings if isinstance(settings, FlightSettings) else load_settings(settings)
        self.num_vehicles = num_vehicles
        self._lib = load_library()
        self.params = build_params(vehicle, self.gains, self.settings)
        self._instance_size = int(self._lib.fg_instance_size())
        self._state_size = int(self._lib.fg_state_size())
        # float64 storage keeps each opaque instance 8-byte aligned.
        self._instances = np.zeros(num_vehicles * self._instance_size // 8, dtype=np.float64)
        self._first_instance = self._instances.ctypes.data  # address of instance 0 (the array never moves)
        self._vehicle_states = np.zeros(num_vehicles, dtype=VEHICLE_STATE_DTYPE)
        self.commands = np.zeros(num_vehicles, dtype=COMMAND_DTYPE)
        self.outputs = np.zeros(num_vehicles, dtype=OUTPUT_DTYPE)
        self._pointers = (
            ctypes.c_int32(num_vehicles),
            ctypes.c_void_p(self._instances.ctypes.data),
            ctypes.c_void_p(self._vehicle_states.ctypes.data),
            ctypes.c_void_p(self.commands.ctypes.data),
            ctypes.c_void_p(self.outputs.ctypes.data),
        )
        self.kernel_batch = abi.Batch(
            num_vehicles, self._instances.ctypes.data, self.commands.ctypes.data, self.outputs.ctypes.data, 0
        )
        """The instances as ``fg_step_rows`` sees them (``fg_batch``), for C code that steps the firmware
        from the world's packed states; its ``row_stride`` is the caller's to set."""
        self._command_fields = {name: self.commands[name] for name in COMMAND_DTYPE.names}
        self._status = self.outputs["status"]
        self._rotor_speeds = self.outputs["rotor_speeds"]
        # fg_vehicle_state is 13 packed doubles: the C array seen as plain (N, 13) float64 rows, and one
        # column view per field (plain slices copy faster than structured-field assignment).
        self._state_rows = self._vehicle_states.view(np.float64).reshape(num_vehicles, -1)
        self._state_columns = tuple(
            self._state_rows[:, offset // 8 : offset // 8 + dtype.shape[0]]
            for dtype, offset in (VEHICLE_STATE_DTYPE.fields[name][:2] for name in VEHICLE_STATE_DTYPE.names)
        )
        self._initialise()

    def _initialise(self) -> None:
        """``fg_init`` every instance with :attr:`params`, then :meth:`reset`."""
        for index in range(self.num_vehicles):
            result = abi.Result(self._lib.fg_init(self._instance_pointer(index), ctypes.byref(self.params)))
            if result is not abi.Result.OK:
                raise FirmwareError(f"fg_init failed for vehicle {index}: {result.name}")
        self.reset()

    def set_packet_period(self, seconds: float) -> None:
        """Tell the firmware how often uplink packets come, s: TRAJECTORY mode extrapolates each packet
        for at most this long (0 holds each packet as sent). The envs set their agent step.

        Re-initialises every instance (power-on, as after :meth:`reset`): call it before flying.

        Raises:
            ConfigError: ``seconds`` is not a number, or the firmware rejects it (negative, non-finite
                or above ``failsafe_timeout``).
        """
        if isinstance(seconds, bool) or not isinstance(seconds, numbers.Real):
            raise ConfigError("packet_period", seconds, "must be a number of seconds >= 0")
        settings = dataclasses.replace(self.settings, packet_period=float(seconds))
        self.params = build_params(self.vehicle, self.gains, settings)
        self.settings = settings
        self._initialise()

    def _instance_pointer(self, index: int) -> int:
        if not 0 <= index < self.num_vehicles:
            raise ConfigError("vehicle", index, f"must be in [0, {self.num_vehicles})")
        return self._first_instance + index * self._instance_size

    def reset(self, vehicles: Sequence[int] | None = None) -> None:
        """Instances back to power-on (disarmed, landed, no mission), their commands and outputs zeroed: every
        instance, or only those of ``vehicles`` (indices; the others fly on untouched).

        Raises:
            ConfigError: An index outside [0, N).
        """
        indices = range(self.num_vehicles) if vehicles is None else [int(index) for index in vehicles]
        for index in indices:
            self._lib.fg_reset(self._instance_pointer(index))
        rows = slice(None) if vehicles is None else indices
        self.commands[rows] = np.zeros(1, dtype=COMMAND_DTYPE)
        self.outputs[rows] = np.zeros(1, dtype=OUTPUT_DTYPE)

    def command(
        self,
        mode: abi.Mode,
        *,
        vehicles: int | slice | Sequence[int] = slice(None),
        arm: abi.ArmRequest = abi.ArmRequest.KEEP,
        position: np.ndarray | Sequence[float] | None = None,
        velocity: np.ndarray | Sequence[float] | None = None,
        acceleration: np.ndarray | Sequence[float] | None = None,
        yaw: float | np.ndarray | None = None,
        yaw_rate: float | np.ndarray | None = None,
        yaw_acceleration: float | np.ndarray | None = None,
        thrust: float | np.ndarray | None = None,
        roll: float | np.ndarray | None = None,
        pitch: float | np.ndarray | None = None,
        rotor_speeds: np.ndarray | Sequence[float] | None = None,
    ) -> None:
        """Write a fresh uplink packet for ``vehicles`` (fields left None keep their value).

        Units: position m, velocity m/s, acceleration m/s^2 (world ENU); yaw,
        roll, pitch rad; yaw_rate rad/s; yaw_acceleration rad/s^2; thrust N;
        rotor_speeds rad/s. Validation happens on board: a NaN or
        out-of-range field sets Status.COMMAND_INVALID and the packet is ignored.

        Raises:
            ConfigError: A ``mode`` or ``arm`` that is not an integer of int32 range (the enums' members are),
                or a field that is not a number or an array of numbers of its shape for ``vehicles``
                (nothing is written).
        """
        for name, code in (("mode", mode), ("arm", arm)):
            if isinstance(code, bool) or not isinstance(code, (int, np.integer)) or not INT32_MIN <= code <= INT32_MAX:
                raise ConfigError(name, code, "must be an integer in the int32 range (a member of its enum)")
        fields = self._command_fields
        given = [
            (name, value) for name, value in (
                ("position", position), ("velocity", velocity), ("acceleration", acceleration), ("yaw", yaw),
                ("yaw_rate", yaw_rate), ("yaw_acceleration", yaw_acceleration), ("thrust", thrust), ("roll", roll),
                ("pitch", pitch), ("rotor_speeds", rotor_speeds),
            ) if value is not None
        ]
        staged = []
        for name, value in given:  # every field checked before any is written
            target = fields[name][vehicles]
            try:
                staged.append((name, np.broadcast_to(np.asarray(value, dtype=np.float64), target.shape)))
            except (TypeError, ValueError):
                reason = f"must be a number or an array of numbers of shape {target.shape}"
                raise ConfigError(name, value, reason) from None
        fields["mode"][vehicles] = int(mode)
        fields["arm"][vehicles] = int(arm)
        for name, value in staged:
            fields[name][vehicles] = value
        self.mark_fresh(vehicles)

    def mark_fresh(self, vehicles: int | slice | Sequence[int] = slice(None)) -> None:
        """Bump the sequence of ``vehicles``' packets: the firmware treats them as newly received.

        Use after writing :attr:`commands` fields directly (the fast path for planners).
        Not calling it simulates a silent uplink (the failsafe counts from the last fresh packet).
        """
        sequence = self._command_fields["sequence"]
        if isinstance(vehicles, slice) and vehicles == EVERY_VEHICLE:
            np.add(sequence, SEQUENCE_STEP, out=sequence)  # the ufunc alone: indexing costs more than the add
        else:
            sequence[vehicles] += SEQUENCE_STEP  # uint32 arithmetic wraps at 2**32

    def step(
        self, position: np.ndarray, velocity: np.ndarray, quaternion: np.ndarray, body_rates: np.ndarray
    ) -> np.ndarray:
        """One control period for all N vehicles, from arrays (N, 3), (N, 3), (N, 4), (N, 3).

        Returns:
            The (N,) uint32 status words (a view into :attr:`outputs`; bits :class:`~.abi.Status`).
            Rotor speed commands are in :attr:`rotor_speeds`.
        """
        position_rows, velocity_rows, quaternion_rows, rate_rows = self._state_columns
        position_rows[...] = position
        velocity_rows[...] = velocity
        quaternion_rows[...] = quaternion
        rate_rows[...] = body_rates
        self._lib.fg_step_batch(*self._pointers)
        return self._status

    def step_packed(self, rows: np.ndarray) -> np.ndarray:
        """:meth:`step` from one (N, >= 13) float64 array whose first 13 columns are position,
        velocity, quaternion and body rates in that order (``fg_vehicle_state``; the world's
        ``VehicleStates.packed`` is laid out so): one copy instead of four.

        Raises:
            ConfigError: If ``rows`` is not (N, >= 13).
        """
        width = self._state_rows.shape[1]
        if rows.ndim != 2 or rows.shape[0] != self.num_vehicles or rows.shape[1] < width:
            raise ConfigError("rows", rows.shape, f"must have shape ({self.num_vehicles}, >= {width})")
        np.copyto(self._state_rows, rows[:, :width])
        self._lib.fg_step_batch(*self._pointers)
        return self._status

    def step_state(self, state: EstimatedState) -> np.ndarray:
        """:meth:`step` from an object with position, velocity, quaternion and body_rates arrays."""
        return self.step(state.position, state.velocity, state.quaternion, state.body_rates)

    @property
    def rotor_speeds(self) -> np.ndarray:
        """(N, 4) rotor speed commands of the last step, rad/s (a view)."""
        return self._rotor_speeds

    @property
    def status(self) -> np.ndarray:
        """(N,) status words of the last step (bits :class:`~.abi.Status`)."""
        return self._status

    def save_state(self, vehicle: int) -> bytes:
        """The complete mutable state of one instance as an opaque blob."""
        blob = ctypes.create_string_buffer(self._state_size)
        result = abi.Result(self._lib.fg_get_state(self._instance_pointer(vehicle), blob, self._state_size))
        if result is not abi.Result.OK:
            raise FirmwareError(f"fg_get_state failed for vehicle {vehicle}: {result.name}")
        return blob.raw

    def restore_state(self, vehicle: int, blob: bytes) -> None:
        """Put back a blob from :meth:`save_state` (same library build and parameters).

        The firmware checks every field of the blob before it restores it (index and counts against
        their arrays, enums and flags in range, doubles finite and bounded; ``firmware/README.md``,
        "State save and restore"). A refused blob leaves the instance as it was.

        Raises:
            FirmwareStateError: The blob has the wrong size, another ABI version, or a field out of
                range for this controller; ``field`` names it (e.g. ``"mission.index"``).
        """
        result = abi.Result(self._lib.fg_set_state(self._instance_pointer(vehicle), blob, len(blob)))
        if result is abi.Result.OK:
            return
        source = f"the state blob for vehicle {vehicle}"
        if result is not abi.Result.ERR_BLOB:  # ERR_SIZE: the instance is initialised, the blob not NULL
            raise FirmwareStateError("blob", f"{len(blob)} bytes", f"must be fg_state_size() = {self._state_size} "
                                     "bytes, as save_state returns", source)
        state = abi.State.from_buffer_copy(blob)
        field = abi.StateField(self._lib.fg_state_first_invalid(ctypes.byref(state), ctypes.byref(self.params)))
        reason = (f"this library's ABI version is {abi.ABI_VERSION}: the blob is from another build"
                  if field is abi.StateField.ABI_VERSION else
                  "no flight of this controller produces it (see fg_validate_state in firmware/src/fg_validate.h)")
        raise FirmwareStateError(field.field, abi.state_field_value(state, field), reason, source)

    def upload_mission(self, vehicle: int, items: Sequence[MissionItem], acceptance_radius: float) -> None:
        """Replace one vehicle's on-board mission (flown in :attr:`~.abi.Mode.MISSION`).

        Raises:
            ConfigError: Too many or no items, or an item the firmware rejects
                (non-finite, speed outside (0, max_horizontal_speed], radius <= 0).
        """
        if not 1 <= len(items) <= abi.MISSION_CAPACITY:
            raise ConfigError("mission", len(items), f"needs 1 to {abi.MISSION_CAPACITY} waypoints")
        waypoints = (abi.Waypoint * len(items))()
        for slot, item in zip(waypoints, items):
            slot.position[:] = item.position
            slot.yaw = item.yaw
            slot.speed = item.speed
        result = abi.Result(
            self._lib.fg_upload_mission(self._instance_pointer(vehicle), waypoints, len(items), acceptance_radius)
        )
        if result is not abi.Result.OK:
            raise ConfigError(
                "mission", [dataclasses.astuple(item) for item in items],
                f"rejected by the firmware ({result.name}): speeds must be in (0, "
                f"{self.settings.max_horizontal_speed}] m/s, values finite, acceptance_radius={acceptance_radius} > 0",
            )
