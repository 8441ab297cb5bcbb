"""The envs' per-step arithmetic in C (``_env_step``): normalised actions into firmware packets and packed
vehicle states into observation rows. Used through :mod:`formation_gym.envs.actions` and
:mod:`formation_gym.envs.observations`, which build the plans it follows."""
