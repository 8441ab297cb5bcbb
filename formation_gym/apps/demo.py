"""``formation-gym demo``: the main job on embedded defaults.

Flies the thesis waypoint mission WP3 (three waypoints, then Return To Home) in
the pybullet world under the C flight controller: a minimum-snap trajectory
through the route (thesis §7) is planned and fed to the firmware's
trajectory mode every 40 ms. Prints the energy (Wh and mean W), collisions
and completion, and writes a plot of the flight: the flown path beside the
planned trajectory and the waypoint legs, and power, energy and charge over time.
"""

from __future__ import annotations

import argparse
import gymnasium as gym
import numpy as np

from formation_gym.baselines.mission_problem import plan_mission
from formation_gym.baselines.trajectory_policy import TrajectoryPolicy
from formation_gym.envs.missions import load_mission
from formation_gym.envs.single.episode import fly_episode
from formation_gym.envs.single.plotting import plot_episode
from formation_gym.errors import FormationGymError
from formation_gym.planners import make_planner

#: Points at which the planned trajectory is drawn.
PLANNED_SAMPLES = 500


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args.mission)
    env = gym.make("formation_gym/Waypoints-v0", mission=mission, action_type="trajectory", vehicle=args.vehicle)
    try:
        codec = env.unwrapped.codec
        plan = plan_mission(
            make_planner(args.planner), mission, max_speed=float(codec.max_speed[0]), max_acceleration=args.max_acceleration
        )
        if plan.trajectory is None:
            raise FormationGymError(f"planner {args.planner} failed: {plan.status.name}: {plan.reason}")
        policy = TrajectoryPolicy(plan.trajectory, codec)
        print(mission.describe())
        print(f"plan: {plan.method}, {len(plan.sections)} rest-to-rest sections, {plan.trajectory.duration:.1f} s, planned in {1e3 * plan.solve_time_s:.1f} ms")
        record = fly_episode(env, lambda time_s, observation: policy.action(time_s), seed=args.seed)
    finally:
        env.close()
    energy_model = env.unwrapped.stack.meter.model.describe()["id"]
    reached = f"route points reached: {env.unwrapped.task.next_index - 1}/{len(env.unwrapped.task.route) - 1}"
    print(f"outcome: {record.outcome} after {record.scored_time_s:.2f} s ({reached})")
    counted = "to the completion tick" if record.completion else "over the whole flight"
    print(f"energy: {record.scored_energy_wh:.3f} Wh {counted}, mean power {record.mean_power_w:.1f} W (model {energy_model}), "
          f"state of charge {100 * record.soc[-1]:.1f} %")
    planned = plan.trajectory.sample(record.time_s).position
    tracking = float(np.sqrt(np.mean(np.sum((record.position - planned) ** 2, axis=1))))
    print(f"collisions: {len(record.collisions)}; path flown {record.path_length_m:.1f} m; RMS error to the planned trajectory {tracking:.3f} m")
    drawn = plan.trajectory.sample(np.linspace(0.0, plan.trajectory.duration, PLANNED_SAMPLES)).position
    written = plot_episode(record, args.plot, title=f"{mission.name} / {plan.method}", planned=drawn,
                           route=env.unwrapped.task.route)
    print(f"plot: {written}")
    return 0 if record.outcome == "success" else 1
