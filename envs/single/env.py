"""The one single-UAV Gymnasium env: a task flown through the flight stack (world, firmware, energy).

Tasks (``formation_gym.envs.single.tasks``) add only their start, target,
reward and success; everything else lives here once: the action types, the
observation layout, the tick loop (through :class:`~formation_gym.envs.flight.FlightStack`),
termination, ``info`` and rendering.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from formation_gym.envs.flight import build_stack, ticks_per_agent_step
from formation_gym.envs.outcome import ARENA_MARGIN_M, CRASHED_BIT, Outcome, collision_info, is_collision, on_ground, outcome_of
from formation_gym.envs.world.camera import camera_frame, require_display
from formation_gym.envs.single.actions import ActionCodec, ActionType
from formation_gym.envs.single.observations import ObservationInputs, ObservationLayout
from formation_gym.envs.single.tasks.base import Target, Task, distance
from formation_gym.envs.world import DEFAULT_EFFECTS, AeroEffect, Backend, CollisionEvent, WindSpec
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest

#: Default agent rate, Hz (the thesis updated its reference every 40 ms).
DEFAULT_AGENT_HZ = 25

#: The ``live`` mask of a vehicle whose radio link is down.
NO_LINK = np.zeros(1, dtype=bool)

#: Render camera distance from the vehicle, m.
CAMERA_DISTANCE_M = 4.0


class SingleUAVEnv(gym.Env):
    """A single-UAV task (see each task's env card for its target, reward and success).

    Args:
        task: The task.
        action_type: An :class:`~formation_gym.envs.single.actions.ActionType` or its name.
        agent_hz: Agent decisions per second; must divide the controller's 250 Hz.
        substeps: Physics substeps per controller tick.
        effects: Aerodynamic effect names, or ``"all"`` / ``"none"``; by default
            :data:`~formation_gym.envs.world.DEFAULT_EFFECTS` (body drag, rotor drag, ground effect).
            ``()``, ``[]`` or ``"none"`` flies the bare rigid-body model.
        wind: Wind for the ``wind`` effect, a WindSpec or a mapping of its fields (default: the task's).
        sensor_noise: Fly the controller on a noisy estimate (thesis avionics error levels).
        vehicle: Vehicle name or YAML path.
        energy_model: Power model id ("momentum" or "bldc").
        backend: "pybullet" or "analytic".
        dict_observation: Observations as a dict of named parts instead of one vector.
        render_mode: None, "rgb_array" (headless TinyRenderer) or "human" (pybullet GUI; on Linux it needs a
            display, DISPLAY or WAYLAND_DISPLAY set, else a ConfigError is raised before pybullet starts).

    ``info`` carries the energy entries of :data:`~formation_gym.envs.energy.meter.INFO_KEYS` every step
    (``power_w`` of the step's last controller tick, ``mean_power_w`` over the whole step) and ``completion``:
    None, except on the step that completes the task (outcome "success"), where it is
    ``{"time_s": s, "energy_wh": Wh}`` at the controller tick at which the task's completion condition first
    held (:attr:`TaskStep.completion_tick <formation_gym.envs.single.tasks.base.TaskStep.completion_tick>`),
    at or before the step's end.

    After a step that terminated or truncated the episode, ``step`` raises
    :class:`gymnasium.error.ResetNeeded` until the next ``reset``; after :meth:`close`, every ``step``,
    ``reset``, ``render`` and :attr:`current_target` raises :class:`~formation_gym.errors.EnvClosedError`.

    Action space: ``Box(-1, 1, (k,), float32)``, per component as in the action table of
    ``envs/single/README.md`` (section "Action table"). Observation space: ``Box((32,), float32)`` (or a
    ``Dict`` of its parts), as in the observation table of ``envs/single/README.md`` (section
    "Observation table").

    Example:
        >>> import numpy as np
        >>> from formation_gym.envs.single.env import SingleUAVEnv
        >>> from formation_gym.envs.single.tasks.hover import HoverTask
        >>> env = SingleUAVEnv(HoverTask(height=1.0), action_type="position", dict_observation=True)
        >>> observation, info = env.reset(seed=0)
        >>> env.action_space.shape, list(observation)[:3], [round(float(x), 2) for x in observation["target_offset"]]
        ((4,), ['position', 'attitude', 'velocity'], [0.0, 0.0, 0.95])
        >>> for _ in range(3):  # position actions: a = 0 is the arena's centre
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), info["outcome"], info["is_success"]
        (0.12, None, False)
        >>> env.close()
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": DEFAULT_AGENT_HZ}

    def __init__(
        self,
        task: Task,
        *,
        action_type: ActionType | str = ActionType.VELOCITY,
        agent_hz: int = DEFAULT_AGENT_HZ,
        substeps: int = 1,
        effects: str | Iterable[str | AeroEffect] = DEFAULT_EFFECTS,
        wind: WindSpec | Mapping[str, Any] | None = None,
        sensor_noise: bool = False,
        vehicle: str = "thesis_f450",
        energy_model: str = "momentum",
        backend: Backend | str = Backend.PYBULLET,
        dict_observation: bool = False,
        render_mode: str | None = None,
    ) -> None:
        try:
            self.action_type = ActionType(action_type)
        except ValueError:
            raise ConfigError("action_type", action_type, f"must be one of {[item.value for item in ActionType]}") from None
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError("render_mode", render_mode, f"must be None or one of {self.metadata['render_modes']}")
        if render_mode == "human":
            require_display("render_mode", render_mode)
        self.task = task
        self.render_mode = render_mode
        try:
            backend = Backend(backend)
        except ValueError:
            raise ConfigError("backend", backend, f"must be one of {[item.value for item in Backend]}") from None
        self.stack = build_stack(
            task.world_spec(), num_vehicles=1, effects=effects, wind=wind, vehicle=vehicle, backend=backend,
            substeps=substeps, gains=task.gains, energy_model=energy_model, sensor_noise=sensor_noise,
            gui=render_mode == "human",
        )
        self.agent_hz = agent_hz
        self.ticks_per_step = ticks_per_agent_step(self.stack, agent_hz)
        self.stack.controller.set_packet_period(self.ticks_per_step * self.stack.dt)  # one packet per agent step
        self.metadata = {**self.metadata, "render_fps": agent_hz}
        self.codec = ActionCodec(self.action_type, self.stack.vehicle, self.stack.controller, task.arena())
        self.layout = ObservationLayout()
        self.writer = self.layout.writer(self.stack.world.spec.obstacles)
        self.dict_observation = dict_observation
        self.action_space = self.codec.space
        self.observation_space = self.layout.dict_space() if dict_observation else self.layout.box_space()
        self._time_s = 0.0
        self._target: Target | None = None
        self._ended = False
        self._arm_pending = True

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        self.stack.world.require_open("reset()")
        super().reset(seed=seed)
        start = self.task.reset(self.np_random)
        arena = self.task.arena()
        self._arena_low = [float(value) - ARENA_MARGIN_M for value in arena.lower]
        self._arena_high = [float(value) + ARENA_MARGIN_M for value in arena.upper]
        self.stack.reset(start.position[None, :], np.array([start.yaw]), self.np_random)
        self.task.prepare_controller(self.stack.controller)
        self._arm_pending = True
        self._ended = False
        self._time_s = 0.0
        states = self.stack.states
        self._target = self.task.target(0.0, states)
        info = self._info(
            (), progress=0.0, tracking_error=distance(self._target.position, states.rows[0]), success=False,
            outcome=None, status=int(self.stack.status[0]),
        )
        return self._observation(), info

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        self.stack.world.require_open("step()")
        if self._target is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        if self._ended:
            raise gym.error.ResetNeeded("the episode has ended (terminated or truncated): call reset() before step()")
        if self.task.links_lost(self._time_s):
            self.codec.command(action, live=NO_LINK)  # checked, not received
        else:
            self.codec.command(action, ArmRequest.ARM if self._arm_pending else ArmRequest.KEEP)
            self._arm_pending = False
        collisions = self.stack.run(self.ticks_per_step)
        self._time_s += self.ticks_per_step * self.stack.dt
        states = self.stack.states
        verdict = self.task.evaluate(self._time_s, states, collisions, self.stack.trace)
        self._target = self.task.target(self._time_s, states)
        status = int(self.stack.status[0])
        outcome = outcome_of(
            collisions,
            crashed=bool(status & CRASHED_BIT),
            outside=not self._inside_arena(states.rows[0]),
            depleted=bool(self.stack.meter.depleted[0]),
        )
        if outcome is None and verdict.success:
            outcome = Outcome.SUCCESS
        terminated = outcome is not None
        truncated = not terminated and self._time_s >= self.task.time_limit_s - 1e-9
        if truncated:
            outcome = Outcome.TIME_LIMIT
        self._ended = terminated or truncated
        info = self._info(collisions, verdict.progress, verdict.tracking_error_m, verdict.success, outcome, status)
        if outcome is Outcome.SUCCESS:
            time_s, energy_wh = self.stack.trace.completion(verdict.completion_tick, self._time_s)
            info["completion"] = {"time_s": time_s, "energy_wh": energy_wh[0]}
        if self.render_mode == "human":
            self.render()
        return self._observation(), verdict.reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame from a camera behind the vehicle; ``human``: the GUI is live."""
        self.stack.world.require_open("render()")
        if self.render_mode != "rgb_array":
            return None
        return camera_frame(self.stack.world.backend.client, self.stack.states.position[0], CAMERA_DISTANCE_M)

    def close(self) -> None:
        self.stack.close()

    @property
    def current_target(self) -> Target:
        """The task's target for the coming step (position m, velocity m/s, yaw rad)."""
        self.stack.world.require_open("current_target")
        if self._target is None:
            raise gym.error.ResetNeeded("call reset() first")
        return self._target

    # ------------------------------------------------------------------ internals
    def _inside_arena(self, row: list[float]) -> bool:
        """Whether the position at the start of a state row (``VehicleStates.rows``) is inside the task's arena
        (as of the last reset) with the margin."""
        low, high = self._arena_low, self._arena_high
        return low[0] <= row[0] <= high[0] and low[1] <= row[1] <= high[1] and low[2] <= row[2] <= high[2]

    def _observation(self) -> Any:
        target, stack = self._target, self.stack  # set by the reset or step calling this
        assert target is not None
        inputs = ObservationInputs(stack.states.packed, target.position, target.velocity, stack.meter.soc, self.task.origin)
        vector = self.writer.build(inputs)[0]
        return self.layout.split(vector) if self.dict_observation else vector

    def _info(
        self, collisions: tuple[CollisionEvent, ...], progress: float, tracking_error: float, success: bool,
        outcome: Outcome | None, status: int,
    ) -> dict[str, Any]:
        info: dict[str, Any] = self.stack.meter.info(0)
        # Item by item: cheaper than update() with keywords, which first builds a dict of them (every step).
        info["time_s"] = self._time_s
        info["collisions"] = [collision_info(event) for event in collisions if is_collision(event)] if collisions else []
        info["on_ground"] = on_ground(collisions, 0) if collisions else False
        info["progress"] = progress
        info["tracking_error_m"] = tracking_error
        info["is_success"] = success
        info["outcome"] = None if outcome is None else outcome.value
        info["firmware_status"] = status
        info["completion"] = None
        return info
