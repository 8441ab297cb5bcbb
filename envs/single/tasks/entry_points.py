"""The ``vector_entry_point`` of each single-UAV id (:data:`formation_gym.registration.SINGLE_UAV_VECTORS`):
``gym.make_vec(id, num_envs=M, vectorization_mode="vector_entry_point")`` builds a
:class:`~formation_gym.envs.single.vector.SingleUAVVectorEnv` of the id's env class. Imported only when one is made.
"""

from __future__ import annotations

from formation_gym.envs.single.tasks.hover import HoverEnv
from formation_gym.envs.single.tasks.obstacles import ObstaclesEnv
from formation_gym.envs.single.tasks.track import TrackEnv
from formation_gym.envs.single.tasks.waypoints import ReturnToHomeEnv, WaypointsEnv
from formation_gym.envs.single.vector import vector_entry_point

hover_vector = vector_entry_point(HoverEnv)
track_vector = vector_entry_point(TrackEnv)
waypoints_vector = vector_entry_point(WaypointsEnv)
return_to_home_vector = vector_entry_point(ReturnToHomeEnv)
obstacles_vector = vector_entry_point(ObstaclesEnv)
