"""Robot models: the Mini Cheetah alone or with a WidowX 250s / ViperX 300s arm (docs/robots.md)."""

from .assembly import (
    ARM_JOINT_NAMES,
    LEG_JOINT_NAMES,
    RobotConfigError,
    RobotModel,
    build_robot,
    build_spec,
    decimation,
    export_robot,
    load_robot_cfg,
    valid_robots,
)
from .describe import describe_robot, simulate_stand

__all__ = [
    "ARM_JOINT_NAMES",
    "LEG_JOINT_NAMES",
    "RobotConfigError",
    "RobotModel",
    "build_robot",
    "build_spec",
    "decimation",
    "describe_robot",
    "export_robot",
    "load_robot_cfg",
    "simulate_stand",
    "valid_robots",
]
