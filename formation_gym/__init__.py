"""formation_gym: quadcopter formations on pybullet, flown by a C flight controller, scored on energy.

Importing this package is cheap: it does not import pybullet. Environments are
registered with Gymnasium under the ``formation_gym/`` namespace by string
entry points, e.g. ``gym.make("formation_gym/Hover-v0")``; the formation envs by
id through :func:`make_parallel` (PettingZoo parallel API) and :func:`make_aec`, and M of them as one
Gymnasium vector env of agents x envs through :func:`make_parallel_vec`.
"""

from formation_gym.registration import make_aec, make_parallel, make_parallel_vec, register_envs

__all__ = ["make_aec", "make_parallel", "make_parallel_vec"]

__version__ = "0.1.0"

register_envs()
