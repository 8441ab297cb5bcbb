# Parameter-shared PPO on the 2-UAV swap: each agent of one ParallelEnv is one sub-env of a VecEnv,
# so one policy acts for both (total_timesteps counts agent steps: 2 per env step).
name: ppo_formation_swap
env_id: formation_swap_v0
env_kwargs: {num_agents: 2, action_type: velocity}
algo: PPO
policy: MlpPolicy
hyperparameters: {n_steps: 1024, batch_size: 256, learning_rate: 0.0003, gamma: 0.99, policy_kwargs: {log_std_init: -1.0}}
total_timesteps: 1000000
seed: 0
eval: {every_steps: 40960, episodes: 5, success_threshold: 0.8, stop_when_solved: true}
