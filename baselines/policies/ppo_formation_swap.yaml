name: ppo_formation_swap
env_id: formation_swap_v0
algo: PPO
env_kwargs:
  num_agents: 2
  action_type: velocity
policy: MlpPolicy
hyperparameters:
  n_steps: 1024
  batch_size: 256
  learning_rate: 0.0003
  gamma: 0.99
  policy_kwargs:
    log_std_init: -1.0
total_timesteps: 1000000
seed: 0
n_envs: 1
eval:
  every_steps: 40960
  episodes: 5
  success_threshold: 0.8
  stop_when_solved: true
steps: 40960
success_rate: 1.0
