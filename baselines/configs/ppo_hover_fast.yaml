# PPO on Hover-v0, fast: the policy trains on 64 envs of the native vector env on the analytic backend
# (the C rigid-body model, every vehicle of every env in one flight stack, in the default world: body drag,
# rotor drag, ground effect), and is evaluated as ppo_hover.yaml is, on the pybullet backend in the default
# world with seeded Dryden turbulence (0.5 m/s horizontal), 20 episodes, success threshold 0.9: the policy
# transfers from the analytic model to pybullet. Position actions; 2048-step rollouts made of 32 steps of each
# of the 64 envs; ppo_hover.yaml's PPO settings but for fewer, larger steps (learning rate 1e-3, 4 epochs
# instead of 3e-4 and 10) and torch's fused Adam (one kernel per step instead of a loop over the tensors),
# with torch's eps 1e-8 (SB3 sets 1e-5 only when no optimizer_kwargs are given).
# Evaluations cost little before the policy can pass: every 16,384 steps the deterministic policy first flies
# one episode on the training env (precheck: the analytic backend, no turbulence, a fraction of a second), and
# only if it succeeds flies the 20 pybullet episodes, which end at the third failure (the 0.9 then out of
# reach). The run is solved, as before, by a full 20-episode pybullet evaluation with success >= 0.9.
name: ppo_hover_fast
env_id: formation_gym/Hover-v0
env_kwargs: {action_type: position, backend: analytic}
algo: PPO
policy: MlpPolicy
hyperparameters: {n_steps: 32, batch_size: 256, n_epochs: 4, learning_rate: 0.001, gamma: 0.98, ent_coef: 0.0, policy_kwargs: {log_std_init: -1.0, optimizer_kwargs: {fused: true, eps: 1.0e-8}}}
total_timesteps: 600000
seed: 0
n_envs: 64
vec_env: native
eval:
  every_steps: 16384
  episodes: 20
  success_threshold: 0.9
  stop_when_solved: true
  stop_when_unreachable: true
  precheck: {episodes: 1, success_threshold: 1.0, env_kwargs: {}}
  env_kwargs: {backend: pybullet, effects: [body_drag, rotor_drag, ground_effect, wind], wind: {turbulence_intensity: [0.5, 0.5, 0.2]}}
