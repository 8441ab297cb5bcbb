"""Reference trajectory planners: one problem in, one verified plan out (see README.md).

Importing this package registers every planner in :data:`PLANNERS`; the heavy
solvers (cvxpy, ompl) load only when a planner that needs them runs.
"""

from __future__ import annotations

import importlib

from formation_gym.planners.base import PLANNERS, Planner, make_planner, register
from formation_gym.planners.problem import Box, Cylinder, Obstacle, PlanningProblem, VehicleTask
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.trajectory import (
    DiscreteDoubleIntegratorTrajectory,
    PiecewisePolynomial,
    Trajectory,
    TrajectorySample,
)
from formation_gym.planners.verify import VerificationReport, verified, verify_plan

#: Modules whose import registers planners with :func:`register`.
PLANNER_MODULES: tuple[str, ...] = ("min_derivative_planner", "path_planner", "optimal.opt", "optimal.irrt", "optimal.irrtopt", "scp.planner")

for _module in PLANNER_MODULES:
    importlib.import_module(f"formation_gym.planners.{_module}")

__all__ = [
    "PLANNERS",
    "Box",
    "Cylinder",
    "DiscreteDoubleIntegratorTrajectory",
    "Obstacle",
    "PiecewisePolynomial",
    "Plan",
    "PlanStatus",
    "Planner",
    "PlanningProblem",
    "Trajectory",
    "TrajectorySample",
    "VehicleTask",
    "VerificationReport",
    "make_planner",
    "register",
    "verified",
    "verify_plan",
]
