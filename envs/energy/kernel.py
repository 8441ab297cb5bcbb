"""Opening ``libfgenergy.so``, the meter's per-tick arithmetic in C (``envs/energy/src/fg_energy.c``), with ctypes.

The library is compiled by ``pip install`` (setup.py) beside this module. It holds the
only implementation of the rotor flow ratios, the Glauert inflow (Newton steps with
libm's ``log``), both power models' shaft and electrical power, the parasite power,
the battery draw (OCV interpolation, current, sag, charge, cut-offs) and the
rectangle-rule energy sum. :class:`MeterStruct` is the meter as the kernel sees it: the
world's C tick loop calls ``fge_meter_tick`` on it after every tick. :data:`LIBRARY`
declares each function's argument and result types and the library's layout, which
:func:`load_kernel` checks: its ABI version and the size of every struct mirrored here.
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np

from formation_gym.c_libraries import CLibrary, library_path, open_c_library

#: Where setup.py puts the library (beside this module).
LIBRARY_PATH = library_path(__file__, "fgenergy")

#: Must equal FGE_ABI_VERSION in src/fg_energy.h.
ABI_VERSION = 2

#: Rows of the per-rotor work buffer (fg_energy.h).
X, MU, LAMBDA, FLOOR, ARG, IDEAL, PARASITE, SHAFT, CURRENT, VOLTAGE, ROWS = range(11)

#: Power model ids of fge_power_params.model (fg_energy.h).
MOMENTUM, BLDC = 0, 1


class PowerStruct(ctypes.Structure):
    """fge_power_params (fg_energy.h): model id, forward-flight flag and the models' constants (SI)."""

    _fields_ = [
        ("model", ctypes.c_int),
        ("forward_flight", ctypes.c_int),
        ("inv_two_rho_area", ctypes.c_double),
        ("loss_factor", ctypes.c_double),
        ("inv_drive_efficiency", ctypes.c_double),
        ("torque_coefficient", ctypes.c_double),
        ("motor_kv", ctypes.c_double),
        ("winding_resistance", ctypes.c_double),
        ("no_load_current", ctypes.c_double),
        ("avionics_power", ctypes.c_double),
        ("parasite_per_rotor", ctypes.c_double),
        ("profile_rise", ctypes.c_double),
    ]


class BatteryStruct(ctypes.Structure):
    """fge_battery_params (fg_energy.h): the OCV table (pointers to arrays the owner keeps) and pack constants."""

    _fields_ = [
        ("points", ctypes.c_int),
        ("soc_points", ctypes.c_void_p),
        ("pack_ocv_points", ctypes.c_void_p),
        ("four_resistance", ctypes.c_double),
        ("minus_resistance", ctypes.c_double),
        ("inv_charge", ctypes.c_double),
        ("empty_soc", ctypes.c_double),
        ("cutoff_voltage", ctypes.c_double),
    ]


class MeterStruct(ctypes.Structure):
    """fge_meter (fg_energy.h): model and pack constants, the state arrays (owned by the
    :class:`~formation_gym.envs.energy.meter.EnergyMeter`) and the packed-row columns it reads."""

    _fields_ = [
        ("power_params", ctypes.c_void_p),
        ("battery_params", ctypes.c_void_p),
        ("n", ctypes.c_int),
        ("group_size", ctypes.c_int),
        ("dt", ctypes.c_double),
        ("thrust_column", ctypes.c_ssize_t),
        ("speed_column", ctypes.c_ssize_t),
        ("air_column", ctypes.c_ssize_t),
        ("row_stride", ctypes.c_ssize_t),
        ("work", ctypes.c_void_p),
        ("new_power", ctypes.c_void_p),
        ("power", ctypes.c_void_p),
        ("energy_j", ctypes.c_void_p),
        ("soc", ctypes.c_void_p),
        ("voltage", ctypes.c_void_p),
        ("current", ctypes.c_void_p),
        ("depleted", ctypes.c_void_p),
    ]


_P = ctypes.c_void_p
_I = ctypes.c_int
_S = ctypes.c_ssize_t
_D = ctypes.c_double
_POWER = ctypes.POINTER(PowerStruct)
_BATTERY = ctypes.POINTER(BatteryStruct)
_SIGNATURES: dict[str, tuple[type | None, list[type]]] = {
    "fge_inflow_start": (_I, [_I, _I, _P]),
    "fge_inflow_newton": (None, [_I, _P]),
    "fge_inflow_solve": (None, [_I, _I, _P]),
    "fge_inflow_ratio": (None, [_I, _P, _P]),
    "fge_vehicle_power": (None, [_POWER, _I, _P, _S, _P, _S, _P, _S, _P, _P]),
    "fge_open_circuit_voltage": (None, [_BATTERY, _I, _P, _P]),
    "fge_battery_draw": (None, [_BATTERY, _I, _P, _D, _P, _P, _P, _P]),
    "fge_meter_account": (_I, [_BATTERY, _I, _P, _D, _P, _P, _P, _P, _P, _P]),
    "fge_meter_tick": (_I, [ctypes.POINTER(MeterStruct), _P]),
}


#: The kernel as Python declares it (checked by :func:`load_kernel`).
LIBRARY = CLibrary(
    name="energy kernel",
    prefix="fge",
    mirror=__name__,
    abi_version=ABI_VERSION,
    struct_sizes={PowerStruct: "fge_power_params_size", BatteryStruct: "fge_battery_params_size",
                  MeterStruct: "fge_meter_size"},
    signatures=_SIGNATURES,
)


@functools.cache
def load_kernel() -> ctypes.CDLL:
    """The energy kernel from :data:`LIBRARY_PATH`, opened, declared and checked once per process.

    Raises:
        CLibraryError: The library is missing or not loadable, lacks a function, or its ABI version or a
            struct size differs from this module's.
    """
    return open_c_library(LIBRARY_PATH, LIBRARY)


def address(array: np.ndarray) -> ctypes.c_void_p:
    """A ctypes pointer to a NumPy array's data, made once for buffers passed on every tick."""
    return ctypes.c_void_p(array.ctypes.data)


def as_rows(array: np.ndarray) -> tuple[np.ndarray, int]:
    """``array`` (N, width) as float64 rows of adjacent entries, and its row stride in doubles.

    The array itself when the kernel can read it in place (e.g. a column slice of the
    world's packed states), else a C-contiguous copy; keep it alive over the call.
    """
    row_stride, item_stride = array.strides
    if array.dtype != np.float64 or item_stride != 8 or row_stride % 8:
        array = np.ascontiguousarray(array, dtype=np.float64)
        row_stride = array.strides[0]
    return array, row_stride // 8

