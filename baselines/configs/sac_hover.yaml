# SAC on Hover-v0 with position actions (as ppo_hover.yaml).
name: sac_hover
env_id: formation_gym/Hover-v0
env_kwargs: {action_type: position, effects: [body_drag, wind], wind: {turbulence_intensity: [0.5, 0.5, 0.2]}}
algo: SAC
policy: MlpPolicy
hyperparameters: {learning_starts: 1000, buffer_size: 200000, batch_size: 256, gamma: 0.98}
total_timesteps: 100000
seed: 0
eval: {every_steps: 10000, episodes: 20, success_threshold: 0.8}
