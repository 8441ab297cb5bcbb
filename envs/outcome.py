"""How an episode (or one vehicle's part of it) ended, and collision events as plain data."""

from __future__ import annotations

import enum
from typing import Any

from formation_gym.envs.world import CollisionEvent, CollisionKind
from formation_gym.firmware import Status

#: The firmware's crash flag as a plain int, to test status words (an IntFlag's ``&`` runs in Python).
CRASHED_BIT = int(Status.CRASHED)


class Outcome(enum.Enum):
    """Episode outcomes. ``SUCCESS`` is the only good one; ``TIME_LIMIT`` is a truncation."""

    SUCCESS = "success"
    COLLISION = "collision"
    CRASH = "crash"
    OUT_OF_BOUNDS = "out_of_bounds"
    BATTERY_EMPTY = "battery_empty"
    TIME_LIMIT = "time_limit"

    @property
    def terminal(self) -> bool:
        """True for outcomes that terminate (all but the time limit, which truncates)."""
        return self is not Outcome.TIME_LIMIT


#: Ground contact faster than this is a crash, m/s (a firm landing is about 1 m/s).
CRASH_IMPACT_SPEED_M_S = 2.0

#: How far outside the task's arena a vehicle may stray before the episode ends, m.
ARENA_MARGIN_M = 2.0


def is_collision(event: CollisionEvent) -> bool:
    """Whether a contact counts as a collision: any obstacle or vehicle contact; a ground contact only
    when faster than :data:`CRASH_IMPACT_SPEED_M_S` (standing, taking off and landing are not collisions)."""
    return event.kind is not CollisionKind.GROUND or event.impact_speed > CRASH_IMPACT_SPEED_M_S


def on_ground(collisions: tuple[CollisionEvent, ...], vehicle: int) -> bool:
    """Whether ``vehicle`` touched the ground in these events."""
    return any(event.vehicle == vehicle and event.kind is CollisionKind.GROUND for event in collisions)


def collision_info(event: CollisionEvent) -> dict[str, Any]:
    """A collision event as plain data for ``info``."""
    return {"vehicle": event.vehicle, "kind": event.kind.value, "other_index": event.other_index, "impact_speed": event.impact_speed}


def outcome_of(collisions: tuple[CollisionEvent, ...], crashed: bool, outside: bool, depleted: bool) -> Outcome | None:
    """The terminal outcome of one vehicle this step, if any (collisions first)."""
    if collisions and any(event.kind is not CollisionKind.GROUND for event in collisions):
        return Outcome.COLLISION
    if crashed or (collisions and any(event.impact_speed > CRASH_IMPACT_SPEED_M_S for event in collisions)):
        return Outcome.CRASH
    if outside:
        return Outcome.OUT_OF_BOUNDS
    if depleted:
        return Outcome.BATTERY_EMPTY
    return None
