"""Opening ``libfgsensors.so``, the sensor estimator in C (``envs/sensors/src/fg_sensors.c``), with ctypes.

The library is compiled by ``pip install`` (setup.py) beside this module. It holds the only
implementation of the noisy estimate (the error processes of
:class:`~formation_gym.envs.sensors.estimate.SensorSuite`), its random streams (xoshiro256** seeded by
splitmix64, normals by Marsaglia's polar method; ``src/fg_sensors.h`` documents them) and the estimator
hook ``fgs_estimate`` that the world's C tick loop calls before the controller. :data:`LIBRARY` declares
each function's argument and result types and the library's layout, which :func:`load_kernel` checks:
its ABI version, the size of every struct mirrored here and the packed-row width it was compiled with.
"""

from __future__ import annotations

import ctypes
import functools

from formation_gym.c_libraries import CLibrary, library_path, open_c_library
from formation_gym.envs.world.states import PACKED_WIDTH

#: Where setup.py puts the library (beside this module).
LIBRARY_PATH = library_path(__file__, "fgsensors")

#: Must equal FGS_ABI_VERSION in src/fg_sensors.h.
ABI_VERSION = 1


class ParamsStruct(ctypes.Structure):
    """fgs_params (fg_sensors.h): the error processes per controller tick (decays a = exp(-step / tau), stds in SI)."""

    _fields_ = [
        ("gps_period_ticks", ctypes.c_int32),
        ("reserved", ctypes.c_int32),
        ("gps_decay", ctypes.c_double),
        ("gps_sigma", ctypes.c_double),
        ("gps_velocity_sigma", ctypes.c_double),
        ("baro_sigma", ctypes.c_double),
        ("baro_drift_decay", ctypes.c_double),
        ("baro_drift_sigma", ctypes.c_double),
        ("attitude_decay", ctypes.c_double),
        ("attitude_sigma", ctypes.c_double),
        ("gyro_sigma", ctypes.c_double),
        ("gyro_bias_sigma", ctypes.c_double),
    ]


class VehicleStruct(ctypes.Structure):
    """fgs_vehicle (fg_sensors.h): one vehicle's random stream and error state."""

    _fields_ = [
        ("random", ctypes.c_uint64 * 4),
        ("spare_normal", ctypes.c_double),
        ("has_spare", ctypes.c_int32),
        ("reserved", ctypes.c_int32),
        ("ticks", ctypes.c_int64),
        ("gps_error", ctypes.c_double * 2),
        ("baro_drift", ctypes.c_double),
        ("attitude_error", ctypes.c_double * 3),
        ("gyro_bias", ctypes.c_double * 3),
        ("held_position", ctypes.c_double * 2),
        ("held_velocity", ctypes.c_double * 3),
    ]


class BankStruct(ctypes.Structure):
    """fgs_bank (fg_sensors.h): n vehicles and their shared error levels, the context of ``fgs_estimate``."""

    _fields_ = [
        ("n", ctypes.c_int32),
        ("reserved", ctypes.c_int32),
        ("params", ctypes.POINTER(ParamsStruct)),
        ("vehicles", ctypes.POINTER(VehicleStruct)),
    ]


_P = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[type | None, list[type]]] = {
    "fgs_reset": (None, [ctypes.POINTER(ParamsStruct), ctypes.POINTER(VehicleStruct), ctypes.c_uint64]),
    "fgs_estimate": (None, [ctypes.POINTER(BankStruct), _P, _P]),
}

#: The estimator as Python declares it (checked by :func:`load_kernel`).
LIBRARY = CLibrary(
    name="sensor estimator",
    prefix="fgs",
    mirror=__name__,
    abi_version=ABI_VERSION,
    struct_sizes={ParamsStruct: "fgs_params_size", VehicleStruct: "fgs_vehicle_size", BankStruct: "fgs_bank_size"},
    signatures=_SIGNATURES,
    row_widths={"FG_PACKED_WIDTH": PACKED_WIDTH},
)


@functools.cache
def load_kernel() -> ctypes.CDLL:
    """The estimator from :data:`LIBRARY_PATH`, opened, declared and checked once per process.

    Raises:
        CLibraryError: The file is missing or not loadable, lacks a function, or its ABI version, a struct size
            or the packed-row width differs from this module's.
    """
    return open_c_library(LIBRARY_PATH, LIBRARY)
