"""Loading ``libfgworld.so``, the world's per-substep arithmetic in C (``envs/world/src/fg_world.c``), with ctypes.

The library is compiled by ``pip install`` (setup.py) beside this module. It holds
the only implementation of the motor lag, the rotor thrust, the aerodynamic effects
(ground effect, body and rotor drag, downwash, the Dryden wind filter) and the packing
of the vehicle states (body-frame rates and airspeed). The same source is compiled into
the pybullet tick loop (``_bullet_loop``); the analytic backend's substeps call it here.
Each function's argument and result types are declared once, so calls cost no
per-call type inference.
"""

from __future__ import annotations

import ctypes
import functools

from formation_gym.errors import FormationGymError
from formation_gym.native import library_path, load_declared

#: Where setup.py puts the library (beside this module).
LIBRARY_PATH = library_path(__file__, "fgworld")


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


_P = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[type | None, list[type]]] = {
    "fgw_thrusts": (None, [ctypes.POINTER(RotorParams), ctypes.c_int, _P, _P, _P]),
    "fgw_pack_states": (None, [ctypes.c_int, _P, _P, _P, _P, _P]),
    "fgw_ground_factor": (None, [ctypes.POINTER(Model), ctypes.c_int, _P, _P]),
    "fgw_substep_forces": (ctypes.c_int, [ctypes.POINTER(Model), ctypes.c_int, _P, _P, ctypes.c_ssize_t, _P, _P, _P, _P, _P]),
    "fgw_air_velocity": (None, [ctypes.POINTER(Model), ctypes.c_int, _P, _P, _P, _P]),
    "fgw_wind_step": (None, [ctypes.POINTER(Wind), _P, _P, _P]),
    "fgw_wind_output": (None, [ctypes.POINTER(Wind), _P, _P]),
}


@functools.cache
def load_kernel() -> ctypes.CDLL:
    """The world kernel from :data:`LIBRARY_PATH`, loaded and declared once per process.

    Raises:
        FormationGymError: The library is missing, not loadable or lacks a function.
    """
    library = load_declared(LIBRARY_PATH, _SIGNATURES, FormationGymError, "world kernel")
    return library


def address(array: object) -> ctypes.c_void_p:
    """A ctypes pointer to a NumPy array's data, made once for buffers passed on every tick."""
    return ctypes.c_void_p(array.ctypes.data)  # type: ignore[attr-defined]
