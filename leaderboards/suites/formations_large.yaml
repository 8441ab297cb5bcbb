name: formations_large
description: >-
  The chapter-7 formation scenarios at 8 and 16 UAVs, one team per run, energy summed over the team.
  formation_swap_v0: N UAVs evenly spaced on a circle of radius 5 m, 2 m up, each flies to its antipode, so
  every straight line crosses the centre; formation_obstacles_v0 pillar: the same swap around a cylinder of
  radius 1 m on the circle centre. Starts are jittered by up to 0.25 m in x and y, drawn from the episode seed.
  Entered: the sequential convex programming planner (scp, the reference: one joint plan of the whole team),
  the naive straight line (it flies through the other vehicles and the pillar) and the shipped
  parameter-shared PPO policy (trained on the 2-UAV swap; velocity actions). Each policy flies with its own
  action type. IRRTOPT* is not entered: at its default settings it plans the 8-UAV pillar but finds no plan
  for the 8- and 16-UAV swaps on any public seed (prioritised and joint coordination of tubes that all cross
  the centre fail), so the team would hover to the time limit.
task: {formation: formation_swap_v0}
env_kwargs: {start_jitter_m: 0.25}
vehicle: thesis_f450
controller_abi: 2
scorer_version: 2
reference: scp
cases:
  swap_8: {num_agents: 8}
  swap_16: {num_agents: 16}
  pillar_8: {task: {formation: formation_obstacles_v0}, num_agents: 8}
  pillar_16: {task: {formation: formation_obstacles_v0}, num_agents: 16}
seeds: {public: [0, 1, 2], held_out: 2}
entries:
  - scp
  - straight_line
  - ppo_formation_swap
