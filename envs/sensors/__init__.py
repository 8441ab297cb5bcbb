"""Sensor models: what the flight controller sees instead of the true state when noise is on."""

from formation_gym.envs.sensors.estimate import NoisyEstimator, SensorSuite, draw_seeds

__all__ = ["NoisyEstimator", "SensorSuite", "draw_seeds"]
