"""The action codec: the scaling table of every action type, the checks, and packets written only when they pass."""

import ctypes
import math

import numpy as np
import pytest

from formation_gym.envs.actions import ActionCodec, ActionStatus, ActionType, Arena
from formation_gym.errors import ConfigError, NonFiniteInputError
from formation_gym.firmware import ArmRequest, FlightController, Mode
from formation_gym.vehicles import load_vehicle

VEHICLE = load_vehicle()
ARENA = Arena((-3.0, -4.0, 0.0), (5.0, 2.0, 6.0))


def make_codec(kind: ActionType, count: int = 1) -> tuple[ActionCodec, FlightController]:
    controller = FlightController(VEHICLE, count)
    return ActionCodec(kind, VEHICLE, controller, ARENA), controller


def packet(controller: FlightController, vehicle: int = 0) -> dict[str, np.ndarray]:
    return {name: np.array(controller.commands[name][vehicle]) for name in controller.commands.dtype.names}


@pytest.mark.parametrize("a", [-1.0, -0.25, 0.0, 0.6, 1.0])
def test_rotor_speeds_are_hover_centred(a):
    codec, controller = make_codec(ActionType.ROTOR_SPEEDS)
    codec.command(np.full(4, a, dtype=np.float32))
    a = float(np.float32(a))
    hover, top = VEHICLE.hover_rotor_speed, VEHICLE.airframe.max_rotor_speed
    expected = hover + a * (top - hover) if a >= 0 else hover + a * hover
    np.testing.assert_allclose(packet(controller)["rotor_speeds"], expected, rtol=1e-15)
    assert packet(controller)["mode"] == int(Mode.DIRECT_MOTORS)


def test_velocity_attitude_and_trajectory_scaling():
    settings = FlightController(VEHICLE).settings
    codec, controller = make_codec(ActionType.VELOCITY)
    codec.command(np.array([0.5, -1.0, 0.25, -0.5], dtype=np.float32))
    fields = packet(controller)
    np.testing.assert_allclose(fields["velocity"], [0.5 * settings.max_horizontal_speed, -settings.max_horizontal_speed, 0.25 * settings.max_vertical_speed])
    assert fields["yaw_rate"] == pytest.approx(-0.5 * settings.max_yaw_rate)

    codec, controller = make_codec(ActionType.ATTITUDE)
    codec.command(np.array([-0.5, 0.5, -1.0, 1.0], dtype=np.float32))
    fields = packet(controller)
    assert fields["thrust"] == pytest.approx(0.5 * VEHICLE.weight)
    assert (fields["roll"], fields["pitch"]) == pytest.approx((0.5 * settings.max_tilt, -settings.max_tilt))
    assert fields["yaw"] == pytest.approx(math.pi)

    codec, controller = make_codec(ActionType.TRAJECTORY)
    codec.command(np.array([1.0, -1.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, -0.5, 0.25], dtype=np.float32))
    fields = packet(controller)
    np.testing.assert_allclose(fields["position"], [5.0, -4.0, 3.0])
    assert fields["velocity"][0] == pytest.approx(0.5 * settings.max_horizontal_speed)
    assert fields["acceleration"][2] == pytest.approx(-0.5 * settings.max_acceleration)
    assert fields["yaw"] == pytest.approx(0.25 * math.pi)
    assert fields["mode"] == int(Mode.TRAJECTORY)


def test_position_actions_zero_the_feed_forward_terms():
    codec, controller = make_codec(ActionType.POSITION)
    controller.commands["velocity"][0] = 7.0  # left over from another mode
    codec.command(np.array([0.0, 0.5, -1.0, 0.0], dtype=np.float32))
    fields = packet(controller)
    np.testing.assert_allclose(fields["position"], [1.0, 0.5, 0.0])
    assert not fields["velocity"].any() and not fields["acceleration"].any() and fields["yaw_rate"] == 0.0


def test_thrust_and_moments_are_mixed_into_rotor_speeds():
    codec, controller = make_codec(ActionType.THRUST_MOMENTS)
    action = np.array([0.2, 0.1, -0.3, 0.05], dtype=np.float64)
    codec.command(action)
    thrust = VEHICLE.weight + 0.2 * (VEHICLE.max_total_thrust - VEHICLE.weight)
    wrench = np.array([thrust, *(action[1:] * codec.max_moments)])
    rotor_thrusts = np.clip(np.linalg.solve(VEHICLE.thrust_to_wrench, wrench), 0.0, None)
    expected = np.sqrt(rotor_thrusts / VEHICLE.airframe.thrust_coefficient)
    np.testing.assert_allclose(packet(controller)["rotor_speeds"], expected, rtol=1e-12)
    np.testing.assert_allclose(VEHICLE.thrust_to_wrench @ (expected**2 * VEHICLE.airframe.thrust_coefficient), wrench, rtol=1e-9)


def test_each_command_is_a_fresh_packet_carrying_the_arm_request():
    codec, controller = make_codec(ActionType.VELOCITY, count=2)
    codec.command(np.zeros((2, 4), dtype=np.float32), ArmRequest.ARM)
    assert controller.commands["sequence"].tolist() == [1, 1]
    assert controller.commands["arm"].tolist() == [int(ArmRequest.ARM)] * 2
    codec.command(np.zeros(8), ArmRequest.KEEP)  # any shape of the right size, float64 too
    assert controller.commands["sequence"].tolist() == [2, 2]
    assert controller.commands["arm"].tolist() == [int(ArmRequest.KEEP)] * 2


def test_vehicles_without_a_link_receive_nothing():
    codec, controller = make_codec(ActionType.VELOCITY, count=3)
    codec.command(np.full((3, 4), 0.5, dtype=np.float32), live=np.array([True, False, True]))
    assert controller.commands["sequence"].tolist() == [1, 0, 1]
    assert controller.commands["velocity"][1].tolist() == [0.0, 0.0, 0.0]
    assert controller.commands["velocity"][2, 0] > 0.0


def test_lists_and_other_dtypes_are_converted():
    codec, controller = make_codec(ActionType.VELOCITY)
    codec.command([0.5, 0.0, 0.0, 0.0])
    first = packet(controller)["velocity"].copy()
    codec.command(np.array([[0.5], [0.0], [0.0], [0.0]], dtype=np.float16).T[0])  # non-contiguous float16
    np.testing.assert_array_equal(packet(controller)["velocity"], first)


def test_a_list_of_rows_in_any_dtype_is_one_action_per_vehicle():
    codec, controller = make_codec(ActionType.VELOCITY, count=3)
    rows = [np.full(4, 0.5, dtype=np.float32), np.full(4, 0.5), [0.5, 0.5, 0.5, 0.5]]  # the list row is converted
    codec.command(rows)
    velocity = controller.commands["velocity"].copy()
    codec.command(np.full((3, 4), 0.5))
    np.testing.assert_array_equal(controller.commands["velocity"], velocity)
    assert controller.commands["sequence"].tolist() == [2, 2, 2]
    with pytest.raises(ConfigError, match="3 x 4 values"):
        codec.command([np.zeros(4), np.zeros(3), np.zeros(4)])
    with pytest.raises(NonFiniteInputError):
        codec.command([np.zeros(4), np.zeros(4), np.array([0.0, np.nan, 0.0, 0.0], dtype=np.float32)])
    assert controller.commands["sequence"].tolist() == [2, 2, 2]  # nothing written


def test_float32_rounding_beyond_one_is_clipped():
    codec, controller = make_codec(ActionType.ROTOR_SPEEDS)
    codec.command(np.full(4, np.nextafter(np.float32(1.0), np.float32(2.0))))
    np.testing.assert_array_equal(packet(controller)["rotor_speeds"], VEHICLE.airframe.max_rotor_speed)


@pytest.mark.parametrize(
    ("action", "error", "match"),
    [
        (np.array([0.0, np.nan, 0.0, 0.0]), NonFiniteInputError, "action"),
        (np.array([np.inf, 5.0, 0.0, 0.0]), NonFiniteInputError, "action"),  # non-finite is named first
        (np.array([0.0, 1.01, 0.0, 0.0]), ConfigError, r"\[-1, 1\]"),
        (np.zeros(5), ConfigError, "1 x 4 values"),
        (["a", "b", "c", "d"], ConfigError, "numbers"),
    ],
)
def test_bad_actions_raise_and_write_nothing(action, error, match):
    codec, controller = make_codec(ActionType.VELOCITY)
    before = controller.commands.copy()
    with pytest.raises(error, match=match):
        codec.command(action)
    assert controller.commands.tobytes() == before.tobytes()


@pytest.mark.parametrize(
    "make",
    [
        lambda values: (ctypes.c_double * 4)(*values),  # buffer format "<d"
        lambda values: (ctypes.c_float * 4)(*values),  # "<f"
        lambda values: (ctypes.c_double.__ctype_be__ * 4)(*values),  # ">d": not native, converted
        lambda values: np.array(values, dtype=">f8"),
        lambda values: memoryview(np.array(values)).cast("B").cast("d"),  # "d"
        lambda values: np.array(values, dtype=np.float16),
    ],
    ids=["ctypes-double", "ctypes-float", "ctypes-big-endian", "big-endian", "memoryview", "float16"],
)
@pytest.mark.parametrize("values", [[0, 0, 0, 0], [0.5, -0.25, 1.0, -1.0]])
def test_any_real_buffer_writes_the_same_packet_as_float64(make, values):
    codec, controller = make_codec(ActionType.VELOCITY)
    codec.command(np.array(values, dtype=np.float64))
    expected = packet(controller)
    codec.command(make(values))
    written = packet(controller)
    for name in ("velocity", "yaw_rate", "mode"):
        np.testing.assert_array_equal(written[name], expected[name])
    assert written["sequence"] == expected["sequence"] + 1


def test_ctypes_rows_are_one_action_per_vehicle():
    codec, controller = make_codec(ActionType.VELOCITY, count=2)
    codec.command([(ctypes.c_double * 4)(0.5, 0, 0, 0), (ctypes.c_float * 4)(0, 0.5, 0, 0)])
    assert controller.commands["velocity"][0, 0] > 0.0 and controller.commands["velocity"][1, 1] > 0.0


@pytest.mark.parametrize(
    "action",
    [
        np.zeros(4, dtype=complex),  # the imaginary part would be dropped
        [0.5 + 0.5j, 0.0, 0.0, 0.0],
        ["0.5"] * 4,  # numeric strings are not numbers
        np.array(["0.5"] * 4),
        b"\x00" * 32,
        np.zeros(4, dtype=bool),
        [True, False, True, False],
        np.zeros(4, dtype=object),
        [10**400, 0, 0, 0],  # beyond the float range
        [[0.0, 0.0], [0.0, 0.0, 0.0]],  # ragged
        None,
        {"a": 1},
    ],
    ids=["complex", "complex-list", "str-list", "str-array", "bytes", "bool", "bool-list", "object", "huge-int",
         "ragged", "none", "dict"],
)
def test_non_real_actions_are_refused_with_the_action_error(action):
    codec, controller = make_codec(ActionType.VELOCITY)
    before = controller.commands.copy()
    with pytest.raises(ConfigError, match="numbers") as error:
        codec.command(action)
    assert error.value.field == "action"
    assert controller.commands.tobytes() == before.tobytes()


def test_the_native_writer_reads_ctypes_buffers_without_a_conversion():
    codec, _ = make_codec(ActionType.VELOCITY)
    keep = int(ArmRequest.KEEP)
    assert memoryview((ctypes.c_double * 4)()).format in ("<d", ">d")  # the byte order spelled out
    assert codec._writer.write((ctypes.c_double * 4)(), keep, None) == ActionStatus.OK
    assert codec._writer.write((ctypes.c_float * 4)(), keep, None) == ActionStatus.OK
    swapped = np.zeros(4, dtype=np.dtype(np.float64).newbyteorder())  # the other byte order: converted by the codec
    assert codec._writer.write(swapped, keep, None) == ActionStatus.UNSUPPORTED_BUFFER
