name: formation_keep
description: >-
  Formation keeping with 8 and 16 UAVs (formation_keep_v0): the team flies the task's waypoint route at 1.5 m/s in a
  wedge 2 m apart, the leader on a moving reference, each follower holding its slot turned to the leg's
  heading, in the default world with Dryden turbulence (0.5 m/s horizontal) drawn from the seed. Success: the
  route ended with every agent within 0.5 m of its slot; the formation error is scored. Entered: the task's own
  reference (every agent flies its moving slot through the firmware's trajectory mode). The planners (SCP,
  IRRTOPT*, OPT*, the straight line) plan to fixed goals and have no formation-keeping problem to pose, so they
  are not entered; the shipped PPO policy was trained on the swap, whose observation is one feature shorter.
task: {formation: formation_keep_v0}
env_kwargs: {action_type: trajectory, effects: [body_drag, rotor_drag, ground_effect, downwash, wind], wind: {turbulence_intensity: [0.5, 0.5, 0.2]}}
vehicle: thesis_f450
controller_abi: 2
scorer_version: 2
reference: reference
cases:
  keep_8: {num_agents: 8}
  keep_16: {num_agents: 16}
seeds: {public: [0, 1], held_out: 1}
entries:
  - reference
