"""The envs' per-step arithmetic in C (``_env_step``): normalised actions into firmware packets and packed
vehicle states into observation rows. Used through :mod:`formation_gym.envs.single.actions` and
:mod:`formation_gym.envs.single.observations`, which build the plans it follows."""
