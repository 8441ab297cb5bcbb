# PPO on Hover-v0, fast: the policy trains on 64 envs of the native vector env on the analytic backend
# (the C rigid-body model, every vehicle of every env in one flight stack, in the default world: body drag,
# rotor drag, ground effect), and is evaluated as ppo_hover.yaml is, on the pybullet backend in the default
# world with seeded Dryden turbulence (0.5 m/s horizontal), 20 episodes, success threshold 0.9: the policy
# transfers from the analytic model to pybullet. Position actions and ppo_hover.yaml's PPO settings, its 2048-step
# rollouts made of 32 steps of each of the 64 envs.
name: ppo_hover_fast
env_id: formation_gym/Hover-v0
env_kwargs: {action_type: position, backend: analytic}
algo: PPO
policy: MlpPolicy
hyperparameters: {n_steps: 32, batch_size: 256, learning_rate: 0.0003, gamma: 0.98, ent_coef: 0.0, policy_kwargs: {log_std_init: -1.0}}
total_timesteps: 600000
seed: 0
n_envs: 64
vec_env: native
eval:
  every_steps: 32768
  episodes: 20
  success_threshold: 0.9
  stop_when_solved: true
  env_kwargs: {backend: pybullet, effects: [body_drag, rotor_drag, ground_effect, wind], wind: {turbulence_intensity: [0.5, 0.5, 0.2]}}
