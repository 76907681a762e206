"""The mooring system of a floater: N moorline lines on a 6-DOF vessel.

:class:`MooringSystem` (the lines and their fairleads in the body frame), its statics
(:class:`SystemStatics`: loads at a pose, the analytic 6x6 stiffness, offsets), its
dynamics (:class:`SystemSimulator`), the kinematics of the pose, and the readers of system
configurations (TOML and MoorDyn decks with a coupled body).
"""
from .config import bundled_systems, load_system, system_from_dict
from .kinematics import EULER_ORDERS, body_point_motion, body_points, rotation
from .model import MooringSystem
from .results import LineReport, SystemResult
from .statics import DOFS, SystemStatics, fairlead_stiffness, solve_system, system_stiffness

__all__ = ["DOFS", "EULER_ORDERS", "LineReport", "MooringSystem", "SystemResult",
           "SystemStatics", "body_point_motion", "body_points", "bundled_systems",
           "fairlead_stiffness", "load_system", "rotation", "solve_system",
           "system_from_dict", "system_stiffness"]
