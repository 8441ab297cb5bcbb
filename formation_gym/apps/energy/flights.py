"""The flight that the energy CLI jobs (``hover``, ``sweep``) share: the envs' own flight stack.

N vehicles of one kind, in the envs' default world
(:data:`~formation_gym.envs.world.DEFAULT_EFFECTS`: body drag, rotor drag,
ground effect; the rotors always lag their commands), each flown by its
firmware instance and metered by one energy model, all through
:class:`~formation_gym.envs.flight.FlightStack`, the tick loop the envs fly on.
Positions are world ENU, m; the vehicles start hovering, heading east, with
the firmware at power-on (the first command arms it).
"""

from __future__ import annotations

import numpy as np

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.world import DEFAULT_EFFECTS, Backend, WorldSpec
from formation_gym.errors import ConfigError, FormationGymError
from formation_gym.firmware import ERROR_STATUS, FlightSettings, Status

#: Flight height of the energy jobs, m (the thesis test manoeuvres, ch. 4, hold 2.2 m).
#: Ground effect is on but negligible there for a 10-inch rotor (thrust gain 2e-4).
HOVER_ALTITUDE = 2.2

#: Status bits that end an energy flight as an error: a refused input or a crash.
FAILED_STATUS = int(ERROR_STATUS | Status.CRASHED)


def energy_stack(
    vehicle: str,
    model_id: str,
    positions: np.ndarray,
    *,
    backend: Backend | str = Backend.PYBULLET,
    settings: FlightSettings | str = "default",
) -> FlightStack:
    """A flight stack of ``len(positions)`` vehicles, reset hovering at ``positions`` (N, 3), m.

    Args:
        vehicle: Vehicle name or YAML path.
        model_id: Energy model id.
        positions: (N, 3) start positions, world ENU, m (above the resting height: the vehicles hover there).
        backend: Physics backend or its name.
        settings: Firmware flight settings, or their name or path.

    Raises:
        ConfigError: On an unknown backend (and the stack's own errors: vehicle, model).
    """
    try:
        backend = Backend(backend)
    except ValueError:
        raise ConfigError("backend", backend, f"must be one of {[item.value for item in Backend]}") from None
    positions = np.asarray(positions, dtype=float)
    config = FlightStackConfig(
        vehicle=vehicle, num_vehicles=len(positions), world=WorldSpec(effects=DEFAULT_EFFECTS), backend=backend,
        energy_model=model_id, settings=settings,
    )
    stack = FlightStack(config)
    stack.reset(positions, np.zeros(len(positions)), np.random.default_rng(0))
    return stack


def check_status(stack: FlightStack, tick: int) -> None:
    """Raise if any vehicle's firmware refused an input or crashed in the last tick.

    Raises:
        FormationGymError: Naming the vehicle, its status word and the tick.
    """
    failed = np.flatnonzero(stack.status & FAILED_STATUS)
    if failed.size:
        index = int(failed[0])
        raise FormationGymError(
            f"vehicle {index}: flight controller status {int(stack.status[index]):#x} at tick {tick}"
            " (input refused or crashed)"
        )
