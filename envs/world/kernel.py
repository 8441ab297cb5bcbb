"""Opening the world's kernel in C (``envs/world/src``) with ctypes.

It holds the only implementation of the motor lag, the rotor thrust, the aerodynamic effects
(ground effect, body and rotor drag, downwash, the Dryden wind filter) and the packing
of the vehicle states (body-frame rates and airspeed), ``fg_world.c``, and of the analytic
backend's rigid-body model (RK4, ground floor, contacts), ``fg_rigid.c``. ``pip install``
(setup.py) compiles it once, into the world's tick-loop extension module ``_tick_loop``, which
calls it directly and exports the kernel's functions; :class:`~formation_gym.envs.world.rotors.MotorBank`,
:class:`~formation_gym.envs.world.wind.WindField` and the world's resets call them here, through
ctypes, from that same file. :data:`LIBRARY` declares each function's argument and result types
(once, so calls cost no per-call type inference) and the kernel's layout, which :func:`load_kernel`
checks: its ABI version, the size of every struct mirrored here and the state-row widths it was
compiled with (``fg_boundary.h``), against :data:`~formation_gym.envs.world.backend.STATE_WIDTH` and
:data:`~formation_gym.envs.world.states.PACKED_WIDTH`.
"""

from __future__ import annotations

import ctypes
import functools

from formation_gym.c_libraries import CLibrary, extension_path, open_c_library
from formation_gym.envs.world.backend import STATE_WIDTH
from formation_gym.envs.world.states import PACKED_WIDTH

#: The file the kernel is opened from: the tick loop's extension module, beside this module.
LIBRARY_PATH = extension_path(__file__, "_tick_loop")

#: Must equal FGW_ABI_VERSION in src/fg_world.h.
ABI_VERSION = 3

class RotorParams(ctypes.Structure):
    """fgw_rotor_params: lag gain per step, max rotor speed rad/s, k_F N/(rad/s)^2."""

    _fields_ = [
        ("lag_gain", ctypes.c_double),
        ("max_rotor_speed", ctypes.c_double),
        ("thrust_coefficient", ctypes.c_double),
    ]


class Model(ctypes.Structure):
    """fgw_model: the rotors, the thrust-to-wrench matrix, the hub offsets and the effects' constants and switches."""

    _fields_ = [
        ("rotors", RotorParams),
        ("thrust_to_wrench", ctypes.c_double * 16),
        ("rotor_offsets", ctypes.c_double * 12),
        ("rotor_radius", ctypes.c_double),
        ("drag_area", ctypes.c_double * 3),
        ("rotor_drag_coefficient", ctypes.c_double),
        ("air_density", ctypes.c_double),
        ("disk_area_total", ctypes.c_double),
        ("ground_effect", ctypes.c_int),
        ("body_drag", ctypes.c_int),
        ("rotor_drag", ctypes.c_int),
        ("downwash", ctypes.c_int),
    ]


class Wind(ctypes.Structure):
    """fgw_wind: mean and sigma (m/s, world ENU) and per axis a discrete shaping filter of order 1 or 2."""

    _fields_ = [
        ("mean", ctypes.c_double * 3),
        ("sigma", ctypes.c_double * 3),
        ("order", ctypes.c_int * 3),
        ("a", (ctypes.c_double * 4) * 3),
        ("b", (ctypes.c_double * 2) * 3),
        ("c", (ctypes.c_double * 2) * 3),
    ]


class RigidParams(ctypes.Structure):
    """fgw_rigid_params (src/fg_rigid.h): mass kg, principal inertia kg m^2 (body x, y, z), gravity m/s^2, substep s,
    collision cylinder radius and half height m, whether there is a ground plane and vehicle-vehicle contacts."""

    _fields_ = [
        ("mass", ctypes.c_double),
        ("inertia", ctypes.c_double * 3),
        ("gravity", ctypes.c_double),
        ("dt", ctypes.c_double),
        ("radius", ctypes.c_double),
        ("half_height", ctypes.c_double),
        ("ground", ctypes.c_int32),
        ("vehicle_contacts", ctypes.c_int32),
    ]


class Obstacle(ctypes.Structure):
    """fgw_obstacle (src/fg_rigid.h): a shape code (:data:`.analytic_backend.SHAPE_CODES`) and its six numbers, m:
    box lower and upper corners; cylinder centre x, y, radius, z_min, z_max; sphere centre x, y, z, radius."""

    _fields_ = [("shape", ctypes.c_int32), ("reserved", ctypes.c_int32), ("data", ctypes.c_double * 6)]


_P = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[type | None, list[type]]] = {
    "fgw_thrusts": (None, [ctypes.POINTER(RotorParams), ctypes.c_int, _P, _P, _P]),
    "fgw_pack_states": (None, [ctypes.c_int, _P, _P, _P, _P, _P]),
    "fgw_ground_factor": (None, [ctypes.POINTER(Model), ctypes.c_int, _P, _P]),
    "fgw_substep_forces": (ctypes.c_int, [ctypes.POINTER(Model), ctypes.c_int, _P, _P, ctypes.c_ssize_t, _P, _P, _P, _P, _P]),
    "fgw_air_velocity": (None, [ctypes.POINTER(Model), ctypes.c_int, _P, _P, _P, _P]),
    "fgw_wind_step": (None, [ctypes.POINTER(Wind), _P, _P, _P]),
    "fgw_wind_output": (None, [ctypes.POINTER(Wind), _P, _P]),
    "fgw_rigid_bodies_length": (ctypes.c_size_t, [ctypes.c_int]),
    "fgw_rigid_clear": (None, [ctypes.c_int, _P]),
    "fgw_rigid_place": (None, [ctypes.c_int, _P, ctypes.c_int, _P, _P, _P]),
}


#: The kernel as Python declares it (checked by :func:`load_kernel`).
LIBRARY = CLibrary(
    name="world kernel",
    prefix="fgw",
    mirror=__name__,
    abi_version=ABI_VERSION,
    struct_sizes={RotorParams: "fgw_rotor_params_size", Model: "fgw_model_size", Wind: "fgw_wind_size",
                  RigidParams: "fgw_rigid_params_size", Obstacle: "fgw_obstacle_size"},
    signatures=_SIGNATURES,
    row_widths={"FG_RAW_WIDTH": STATE_WIDTH, "FG_PACKED_WIDTH": PACKED_WIDTH},
)


@functools.cache
def load_kernel() -> ctypes.CDLL:
    """The world kernel from :data:`LIBRARY_PATH`, opened, declared and checked once per process.

    Raises:
        CLibraryError: The file is missing or not loadable, lacks a function, or its ABI version, a struct
            size or a row width differs from this module's.
    """
    return open_c_library(LIBRARY_PATH, LIBRARY)


def address(array: object) -> ctypes.c_void_p:
    """A ctypes pointer to a NumPy array's data, made once for buffers passed on every tick."""
    return ctypes.c_void_p(array.ctypes.data)  # type: ignore[attr-defined]
