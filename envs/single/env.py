"""The one single-UAV Gymnasium env: a one-vehicle view of the env core (:mod:`formation_gym.envs.core`).

Tasks (``formation_gym.envs.single.tasks``) add only their start, target,
reward and success; the core flies them (action checks, the flight stack's
tick loop, outcomes and termination); this view adds the observation layout,
``info`` and rendering.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import EnvSpec

from formation_gym.envs.arguments import bind_task, describe_options, flight_options
from formation_gym.envs.core import DEFAULT_AGENT_HZ, RENDER_MODES, CoreView, FlightCore, StepResult
from formation_gym.envs.observations import ObservationInputs, ObservationLayout
from formation_gym.envs.pickling import ConstructorArguments
from formation_gym.envs.outcome import Outcome, collision_info, is_collision, on_ground
from formation_gym.envs.single.task import SingleTask, Target, distance
from formation_gym.envs.world import DEFAULT_EFFECTS
from formation_gym.envs.world.camera import camera_frame

#: Render camera distance from the vehicle, m.
CAMERA_DISTANCE_M = 4.0


class SingleUAVEnv(ConstructorArguments, CoreView, gym.Env):
    """A single-UAV task (see each task's env card for its target, reward and success).

    Args:
        task: The task (a bound env class, e.g. ``HoverEnv``, takes the task's own arguments instead).
        dict_observation: Observations as a dict of named parts instead of one vector.
        **options: The flight options (:class:`~formation_gym.envs.core.FlightOptions`): ``action_type``,
            ``agent_hz``, ``substeps``, ``effects`` (default :data:`~formation_gym.envs.world.DEFAULT_EFFECTS`:
            body drag, rotor drag, ground effect), ``wind``, ``sensor_noise``, ``vehicle``, ``energy_model``,
            ``backend``, ``time_limit_s`` (default: the task's) and ``render_mode`` (None, "rgb_array" or "human").

    ``info`` carries the energy entries of :data:`~formation_gym.envs.energy.meter.INFO_KEYS` every step
    (``power_w`` of the step's last controller tick, ``mean_power_w`` over the whole step) and ``completion``:
    None, except on the step that completes the task (outcome "success"), where it is
    ``{"time_s": s, "energy_wh": Wh}`` at the controller tick at which the task's completion condition first
    held (:attr:`TaskStep.completion_tick <formation_gym.envs.single.task.TaskStep.completion_tick>`),
    at or before the step's end.

    After a step that terminated or truncated the episode, ``step`` raises
    :class:`gymnasium.error.ResetNeeded` until the next ``reset``; after :meth:`close`, every ``step``,
    ``reset``, ``render`` and :attr:`current_target` raises :class:`~formation_gym.errors.EnvClosedError`.
    The env pickles by its constructor arguments and generator state (:mod:`~formation_gym.envs.pickling`).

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

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": DEFAULT_AGENT_HZ}
    # The spec gym.make gave (see :attr:`spec`): a class default, never ``self.__dict__`` lookups, because
    # reading an instance's ``__dict__`` makes CPython give up its fast attribute access on that instance.
    _spec: EnvSpec | None = None

    #: The task class a bound env class builds from its arguments (None: the env takes a task).
    task_class: ClassVar[type[SingleTask] | None] = None

    def __init_subclass__(cls, task: type[SingleTask] | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if task is not None:
            bind_task(cls, task, SingleUAVEnv.__init__)

    def __init__(self, task: SingleTask, *, dict_observation: bool = False, **options: Any) -> None:
        self._remember((task,), {"dict_observation": dict_observation, **options})
        core = FlightCore(task, flight_options(type(self).__name__, options), DEFAULT_EFFECTS)
        self.view_core(core)
        self.metadata = {**self.metadata, "render_fps": core.agent_hz}
        self.layout = ObservationLayout()
        self.writer = self.layout.writer(self.stack.world.spec.obstacles)
        self.dict_observation = dict_observation
        self.action_space = self.codec.space
        self.observation_space = self.layout.dict_space() if dict_observation else self.layout.box_space()
        self._target: Target | None = None

    @property
    def spec(self) -> EnvSpec | None:
        """The spec ``gym.make`` gave this env (None for an env made directly), its ``max_episode_steps`` the
        env's horizon (:attr:`FlightCore.horizon_steps <formation_gym.envs.core.FlightCore.horizon_steps>`):
        the env truncates itself there, so no TimeLimit wrapper is needed to tell a user or a library."""
        return self._spec

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        self._spec = None if value is None else dataclasses.replace(value, max_episode_steps=self.core.horizon_steps)

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        self.core.require_open("reset()")
        super().reset(seed=seed)
        states = self.core.reset(self.np_random)
        self._target = self.task.target(0.0, states)
        info = self._info(
            None, progress=0.0, tracking_error=distance(self._target.position, states.rows[0]), success=False,
            outcome=None, status=int(self.stack.status[0]),
        )
        return self._observation(), info

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        core = self.core
        if not core.running:  # (closed, not reset, or ended: require_running names which)
            core.require_running()
        core.send(action)
        result = core.advance()
        verdict = result.verdict
        self._target = self.task.target(core.time_s, result.states)
        info = self._info(result, verdict.progress, verdict.tracking_error_m, verdict.success, result.outcome, result.status[0])
        if result.outcome is Outcome.SUCCESS:
            time_s, energy_wh = core.completion(result)
            info["completion"] = {"time_s": time_s, "energy_wh": energy_wh[0]}
        if self.render_mode == "human":
            self.render()
        return self._observation(), verdict.reward, result.terminated, result.truncated, info

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame from a camera behind the vehicle; ``human``: the GUI is live."""
        self.core.require_open("render()")
        if self.render_mode != "rgb_array":
            return None
        return camera_frame(self.stack.world.backend.client, self.stack.states.position[0], CAMERA_DISTANCE_M)

    @property
    def current_target(self) -> Target:
        """The task's target for the coming step (position m, velocity m/s, yaw rad)."""
        self.core.require_open("current_target")
        if self._target is None:
            raise gym.error.ResetNeeded("call reset() first")
        return self._target

    # ------------------------------------------------------------------ internals
    def _observation(self) -> Any:
        target, stack = self._target, self.stack  # set by the reset or step calling this
        assert target is not None
        inputs = ObservationInputs(stack.states.packed, target.position, target.velocity, stack.meter.soc, self.task.origin)
        vector = self.writer.build(inputs)[0]
        return self.layout.split(vector) if self.dict_observation else vector

    def _info(
        self, result: StepResult | None, progress: float, tracking_error: float, success: bool,
        outcome: Outcome | None, status: int,
    ) -> dict[str, Any]:
        info: dict[str, Any] = self.stack.meter.info(0)
        collisions = () if result is None else result.collisions
        # Item by item: cheaper than update() with keywords, which first builds a dict of them (every step).
        info["time_s"] = self.core.time_s
        info["collisions"] = tuple(collision_info(event) for event in collisions if is_collision(event)) if collisions else ()
        info["on_ground"] = on_ground(collisions, 0) if collisions else False
        info["progress"] = progress
        info["tracking_error_m"] = tracking_error
        info["is_success"] = success
        info["outcome"] = None if outcome is None else outcome.value
        info["firmware_status"] = status
        info["completion"] = None
        return info


describe_options(SingleUAVEnv.__init__)
