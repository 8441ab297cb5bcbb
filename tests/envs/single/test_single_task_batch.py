"""Batched task verdicts (envs/single/task.py TaskBatch and each task kind's batch): bit for bit what each task's
own evaluate and target give, for every env they decide; the others left to their tasks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from formation_gym.envs.native._env_step import hold_verdicts
from formation_gym.envs.single.task import (
    StepBatch, TaskBatch, distance, distances, heading, tracking_reward, tracking_terms, wrap_angle,
)
from formation_gym.envs.single.tasks.hover import HOLD_RADIUS_M, HoverTask
from formation_gym.envs.single.tasks.obstacles import ObstacleFieldTask
from formation_gym.envs.single.tasks.route import RouteTask
from formation_gym.envs.single.tasks.track import TrackTask
from formation_gym.envs.single.tasks.waypoints import LinkLossTask
from formation_gym.envs.world import CollisionEvent, CollisionKind, VehicleStates
from formation_gym.envs.world.states import PACKED_WIDTH

COUNT = 48
STEP_S = 0.04


def _bits(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).view(np.int64)


def test_the_array_formulas_give_the_scalar_bits():
    rng = np.random.default_rng(0)
    edges = [0.0, -0.0, math.pi, -math.pi, 7.0]
    values = np.concatenate([rng.normal(0.0, 3.0, 2000), rng.normal(0.0, 1e-12, 100), edges])
    np.testing.assert_array_equal(_bits(wrap_angle(values)), _bits([wrap_angle(value) for value in values.tolist()]))
    a, b = rng.normal(0.0, 5.0, (500, 3)), rng.normal(0.0, 5.0, (500, 3))
    expected = [distance(p, q) for p, q in zip(a.tolist(), b.tolist())]
    np.testing.assert_array_equal(_bits(distances(a, b)), _bits(expected))


def test_the_tracking_terms_in_c_give_the_scalar_bits():
    rng = np.random.default_rng(2)
    count = 3000
    packed = np.zeros((count, PACKED_WIDTH))
    packed[:, 0:3] = rng.normal(0.0, 3.0, (count, 3))
    packed[:10, 0:3] = 0.0  # on the target: zero distance
    quaternions = rng.normal(size=(count, 4))
    quaternions[10:20] = [0.0, 0.0, 1.0, 0.0]  # heading pi: the wrap's edge
    packed[:, 6:10] = quaternions / np.sqrt((quaternions**2).sum(axis=1))[:, None]
    quiet = rng.uniform(size=count) < 0.8
    targets = np.where(np.arange(count)[:, None] < 10, 0.0, rng.normal(0.0, 3.0, (count, 3)))
    yaws = np.concatenate([np.full(20, math.pi), rng.uniform(-math.pi, math.pi, count - 20)])
    terms = tracking_terms(packed, quiet, targets, yaws)
    for env in range(count):
        row = packed[env].tolist()
        if quiet[env]:
            error = distance(targets[env].tolist(), row)
            yaw_error = wrap_angle(float(yaws[env]) - heading(row[6:10]))
            expected = (error, yaw_error, tracking_reward(error, yaw_error))
        else:
            expected = (0.0, 0.0, 0.0)
        got = (terms.error_m[env], terms.yaw_error_rad[env], terms.reward[env])
        np.testing.assert_array_equal(_bits(got), _bits(expected), err_msg=f"env {env}")
    shared = tracking_terms(packed, quiet, targets[100], yaws[100:101])  # one target for every env
    np.testing.assert_array_equal(shared.error_m[quiet], distances(targets[100], packed[:, 0:3])[quiet])


def test_the_tracking_terms_refuse_arrays_of_another_layout():
    packed = np.zeros((4, PACKED_WIDTH))
    quiet = np.ones(4, dtype=bool)
    with pytest.raises(TypeError, match="positions"):
        tracking_terms(packed, quiet, np.zeros((4, 2)), np.zeros(4))
    with pytest.raises(TypeError, match="quiet"):
        tracking_terms(packed, quiet.astype(np.int8), np.zeros(3), np.zeros(1))
    with pytest.raises(TypeError, match="packed"):
        tracking_terms(packed.astype(np.float32), quiet, np.zeros(3), np.zeros(1))


def _states(rng: np.random.Generator, centres: np.ndarray, spread: float, yaw: float) -> np.ndarray:
    """(COUNT, 24) packed rows: positions about ``centres`` ((COUNT, 3) m), small velocities, random attitudes but
    for half the envs level, heading within about 0.1 rad of ``yaw``."""
    packed = np.zeros((COUNT, PACKED_WIDTH))
    packed[:, 0:3] = centres + rng.normal(0.0, spread, (COUNT, 3))
    packed[:, 3:6] = rng.normal(0.0, 0.1, (COUNT, 3))
    quaternions = rng.normal(size=(COUNT, 4))
    half = (yaw + rng.normal(0.0, 0.1, COUNT // 2)) / 2.0
    quaternions[: COUNT // 2] = np.stack([0.0 * half, 0.0 * half, np.sin(half), np.cos(half)], axis=1)
    packed[:, 6:10] = quaternions / np.sqrt((quaternions**2).sum(axis=1))[:, None]
    return packed


#: A gentle ground contact (resting on the ground: not a collision), as a grounded env's vehicle has.
RESTING = (CollisionEvent(0, CollisionKind.GROUND, -1, 0.05),)


def _agree(
    batch: TaskBatch, verdicts: StepBatch, twin, env: int, time_s: float, packed: np.ndarray, grounded: bool = False
):
    """Env ``env``'s verdict (the batch's, else its task's through ``batch.judge``, put into ``verdicts``) must be
    the bits of its ``twin`` task's own evaluate at ``time_s`` on its row of ``packed`` (with a gentle ground contact
    if ``grounded``); returns the twin's."""
    states = VehicleStates.adopt(0.0, packed[env : env + 1])
    contacts = RESTING if grounded else ()
    expected = twin.evaluate(time_s, states, contacts)
    if not verdicts.decided[env]:
        verdicts.put(env, batch.judge(env, time_s, states, contacts, None))
    got = (verdicts.reward[env], verdicts.success[env], verdicts.progress[env], verdicts.tracking_error_m[env])
    np.testing.assert_array_equal(_bits(got), _bits(expected[:4]), err_msg=f"env {env} at {time_s} s")
    return expected


def _fly(make, centres_of, spreads: list[float], times: np.ndarray, yaw: float = 0.0) -> int:
    """Step twin sets of ``COUNT`` tasks: one through its batch (and each undecided env through its own task),
    one env by env, the vehicles about ``centres_of`` the tasks by ``spreads`` (m, one a step); their verdicts must
    agree bit for bit at every step (so the batch leaves its tasks as their own evaluate does), and their targets
    and lost links.
    Returns how many env-steps the batch decided."""
    batched, single = [make() for _ in range(COUNT)], [make() for _ in range(COUNT)]
    for env in range(COUNT):
        batched[env].reset(np.random.default_rng(env))
        single[env].reset(np.random.default_rng(env))
    batch = type(batched[0]).batch_class(batched)
    rng = np.random.default_rng(1)
    decided = 0
    time_s = times.copy()
    for spread in spreads:
        time_s = time_s + STEP_S
        packed = _states(rng, centres_of(single), spread, yaw)
        packed.setflags(write=False)
        quiet = rng.uniform(size=COUNT) < 0.9
        grounded = quiet & (rng.uniform(size=COUNT) < 0.3)  # on the ground, gently: still quiet
        verdicts = batch.evaluate(time_s, packed, quiet, grounded)
        assert not (verdicts.decided & ~quiet).any()  # only quiet envs are decided
        decided += int(verdicts.decided.sum())
        for env in range(COUNT):
            _agree(batch, verdicts, single[env], env, float(time_s[env]), packed, bool(grounded[env]))
        positions, velocities = batch.targets(time_s, VehicleStates.adopt(0.0, packed))
        lost = batch.links_lost(time_s, np.arange(COUNT))
        for env in range(COUNT):
            target = single[env].target(float(time_s[env]), VehicleStates.adopt(0.0, packed[env : env + 1]))
            np.testing.assert_array_equal(_bits(positions[env]), _bits(target.position))
            np.testing.assert_array_equal(_bits(velocities[env]), _bits(target.velocity))
            np.testing.assert_array_equal(lost[env], single[env].links_lost(float(time_s[env])))
    return decided


def test_the_hover_batch_decides_envs_off_the_goal_and_leaves_those_that_may_hold():
    def goals(tasks):
        return np.tile(tasks[0].goal, (COUNT, 1))

    far = _fly(HoverTask, goals, [1.0] * 3, np.zeros(COUNT), yaw=1.0)
    assert far > 0.8 * 3 * COUNT * 0.9  # almost every quiet env is off the goal
    # Off the goal, then on it (a third of the envs within the hold radius and yaw judge themselves): the hold
    # is timed from the batch's last step.
    near = _fly(HoverTask, goals, [1.0, 0.2 * HOLD_RADIUS_M], np.full(COUNT, 5.0), yaw=1.0)
    assert near < 0.8 * 2 * COUNT


def test_the_hover_batch_hands_its_hold_state_to_the_tasks_that_judge_themselves():
    # Twin tasks: off the goal (the batch decides and keeps their hold state), then at rest on it (each task judges
    # itself from the state the batch hands it) until success, whose bonus divides by the step the state gives;
    # one env restarts on the way, and the batch takes its fresh state.
    count = 4
    batched, single = [HoverTask() for _ in range(count)], [HoverTask() for _ in range(count)]
    for task in batched + single:
        task.reset(np.random.default_rng(0))
    batch = HoverTask.batch_class(batched)
    half_yaw = batched[0].yaw / 2.0
    at_goal = np.zeros((count, PACKED_WIDTH))
    at_goal[:, 0:3] = batched[0].goal
    at_goal[:, 6:10] = [0.0, 0.0, math.sin(half_yaw), math.cos(half_yaw)]
    away = at_goal.copy()
    away[:, 2] -= 1.0
    time_s, successes = np.zeros(count), 0
    for step in range(45):
        if step == 3:  # env 1 restarts
            batched[1].reset(np.random.default_rng(1))
            single[1].reset(np.random.default_rng(1))
            batch.restarted([1])
            time_s[1] = 0.0
        time_s = time_s + STEP_S
        packed = away if step < 5 else at_goal
        verdicts = batch.evaluate(time_s, packed, np.ones(count, dtype=bool), np.zeros(count, dtype=bool))
        for env in range(count):
            successes += _agree(batch, verdicts, single[env], env, float(time_s[env]), packed).success
    assert successes >= count  # every env held long enough


def test_the_hold_verdicts_refuse_arrays_of_another_layout():
    count = 4
    packed, quiet = np.zeros((count, PACKED_WIDTH)), np.ones(count, dtype=bool)
    arrays = {name: np.zeros(count) for name in ("time_s", "entry_s", "last_time_s", "reward", "progress", "error")}
    decided = np.zeros(count, dtype=bool)

    def call(**changes):
        given = {"packed": packed, "quiet": quiet, "goal": np.zeros(3), **arrays, "decided": decided, **changes}
        hold_verdicts(
            given["packed"], given["quiet"], given["goal"], 1.0, 2.2, 0.1, 0.1, given["time_s"], given["entry_s"],
            given["last_time_s"], given["reward"], given["progress"], given["error"], given["decided"],
        )

    call()
    for name, bad in (("packed", packed.astype(np.float32)), ("quiet", quiet.astype(np.int8)), ("goal", np.zeros(2)),
                      ("entry_s", np.zeros(count + 1)), ("decided", np.zeros(count + 1, dtype=bool))):
        with pytest.raises(TypeError, match=name):
            call(**{name: bad})
    read_only = np.zeros(count)
    read_only.setflags(write=False)
    with pytest.raises((TypeError, BufferError, ValueError)):
        call(reward=read_only)


@pytest.mark.parametrize("make", [
    lambda: RouteTask("wp3"), lambda: ObstacleFieldTask("thesis"), lambda: ObstacleFieldTask("random", 4, 2),
    lambda: LinkLossTask("wp4"),
])
def test_the_route_batch_decides_envs_that_reach_no_point(make):
    def next_points(tasks):
        return np.array([task.route[min(task.next_index, len(task.route) - 1)] for task in tasks])

    decided = _fly(make, next_points, [0.8] * 8, np.zeros(COUNT))  # about half reach their point each step
    assert 0 < decided < 8 * COUNT


@pytest.mark.parametrize("reference", ["line", "spiral"])
def test_the_track_batch_decides_envs_until_the_reference_ends_near_them(reference):
    def reference_ends(tasks):
        return np.tile(tasks[0].function(tasks[0].duration_s).position, (COUNT, 1))

    duration = TrackTask(reference).duration_s
    times = np.where(np.arange(COUNT) % 2 == 0, duration, np.linspace(0.0, duration, COUNT))  # half at the end
    decided = _fly(lambda: TrackTask(reference), reference_ends, [0.06] * 3, times)
    assert 0 < decided < 3 * COUNT


def test_a_task_kind_that_judges_itself_is_batched_env_by_env():
    class Stricter(HoverTask):
        def evaluate(self, time_s, states, collisions, trace=None):
            return super().evaluate(time_s, states, collisions, trace)._replace(success=False)

    assert Stricter.batch_class is TaskBatch
    assert ObstacleFieldTask.batch_class is RouteTask.batch_class
    assert LinkLossTask.batch_class is not RouteTask.batch_class  # it names its own
    tasks = [Stricter() for _ in range(3)]
    packed = np.zeros((3, PACKED_WIDTH))
    every, none = np.ones(3, dtype=bool), np.zeros(3, dtype=bool)
    verdicts = Stricter.batch_class(tasks).evaluate(np.full(3, STEP_S), packed, every, none)
    assert isinstance(verdicts, StepBatch) and not verdicts.decided.any()


def _landing_twins(make, prepare, position: np.ndarray):
    """Twin sets of COUNT tasks of ``make()``, reset, then put by ``prepare(task)`` in a state from which a landing
    decides the step, and one step of their vehicles resting slowly at ``position`` (m), half of them on the ground
    (gently): the batch must leave exactly the grounded ones to their tasks, and agree with the twins bit for bit."""
    batched, single = [make() for _ in range(COUNT)], [make() for _ in range(COUNT)]
    for env in range(COUNT):
        for task in (batched[env], single[env]):
            task.reset(np.random.default_rng(env))
            prepare(task)
    batch = type(batched[0]).batch_class(batched)
    packed = np.zeros((COUNT, PACKED_WIDTH))
    rng = np.random.default_rng(5)
    packed[:, 0:3] = position + rng.normal(0.0, 0.05, (COUNT, 3))
    packed[:, 3:6] = rng.normal(0.0, 0.05, (COUNT, 3))  # slower than the landed speed
    packed[:, 9] = 1.0
    quiet, grounded = np.ones(COUNT, dtype=bool), np.arange(COUNT) % 2 == 0
    time_s = np.full(COUNT, 5.0)
    verdicts = batch.evaluate(time_s, packed, quiet, grounded)
    np.testing.assert_array_equal(verdicts.decided, ~grounded)  # a landing may decide the step: the task's
    successes = [_agree(batch, verdicts, single[env], env, 5.0, packed, bool(grounded[env])).success for env in range(COUNT)]
    assert successes == grounded.tolist()  # the grounded ones landed and succeeded, the others did not


def test_the_route_batch_leaves_a_landing_on_the_last_point_to_its_task():
    def at_last_point(task):
        task.next_index = len(task.route) - 1

    task = RouteTask("wp3")
    assert task.lands_at_home
    _landing_twins(lambda: RouteTask("wp3"), at_last_point, task.route[-1])


def test_the_link_loss_batch_leaves_a_landing_at_home_after_the_loss_to_its_task():
    def lost_on_the_way(task):
        task.next_index, task._lost = 2, True

    _landing_twins(lambda: LinkLossTask("wp4"), lost_on_the_way, np.array([0.3, -0.2, 0.0]))
