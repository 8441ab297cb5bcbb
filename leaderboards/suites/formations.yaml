name: formations
description: >-
  The formation scenarios of thesis chapter 7, one team per run, energy summed over the team.
  formation_swap_v0: N UAVs evenly spaced on a circle of radius 5 m, 2 m up, each flies to its antipode, so
  every straight line crosses the centre (N = 2 is the thesis pair (0, 0) <-> (10, 0); N = 4).
  formation_obstacles_v0 pillar: the same swap around a cylinder of radius 1 m on the circle centre (N = 2, 4).
  Starts are jittered by up to 0.25 m in x and y, drawn from the episode seed, so seeds differ (held-out seeds
  are meaningful). straight_line is the naive baseline: it flies through the other vehicles and the pillar.
  IRRTOPT* (Informed RRT* tube + convex QP, joint planning) at its default dt 0.2 s and horizon, and with a
  20 s horizon (the reference); OPT* (OPTACC at dt 0.5 s, proven optimal by its branch-and-bound on every case);
  the sequential convex programming planner (scp, one joint plan of the team, a local optimum). The polynomials
  do not pose formations (their crossing plans fail verification), so they are not flown; the 8- and 16-UAV
  versions are the formations_large suite.
task: {formation: formation_swap_v0}
env_kwargs: {action_type: trajectory, start_jitter_m: 0.25}
vehicle: thesis_f450
controller_abi: 2
scorer_version: 2
reference: irrtoptacc?horizon_s=20
cases:
  swap_2: {num_agents: 2}
  swap_4: {num_agents: 4}
  pillar_2: {task: {formation: formation_obstacles_v0}, num_agents: 2}
  pillar_4: {task: {formation: formation_obstacles_v0}, num_agents: 4}
seeds: {public: [0, 1, 2], held_out: 3}
entries:
  - straight_line
  - irrtoptacc
  - irrtoptdacc
  - irrtoptddacc
  - irrtoptacc?horizon_s=20
  - optacc
  - scp
