"""passive-arm: plan and control planar arms whose last joint is passive (De Luca and Oriolo, 2000).

Data flow: URDF -> :func:`load_arm` (Pinocchio model) -> :func:`plan_motion` (flat outputs, degree-7
polynomials) -> :class:`Plan` (link motion, joint trajectory, RNEA torques) -> CSV and figures.
"""

from passive_arm.dynamics import forward_dynamics, inverse_dynamics
from passive_arm.exceptions import (
    ArmSingularityError,
    ArmStructureError,
    CompensatorSignError,
    InvalidDurationError,
    InvalidSamplesError,
    NonFiniteInputError,
    OutputPathError,
    PassiveArmError,
    SingularityError,
    UnknownRobotError,
    URDFNotFoundError,
    URDFParseError,
    WorkspaceError,
)
from passive_arm.export import PLAN_COLUMNS, write_plan_csv
from passive_arm.flat import LinkMotion, LinkState, flat_outputs, link_from_flat
from passive_arm.linearization import linearizing_torques
from passive_arm.model import Arm, load_arm
from passive_arm.planner import plan_motion
from passive_arm.robots import BUNDLED_ROBOTS
from passive_arm.summary import PlanSummary, summarize
from passive_arm.tasks import MOTION_TO_REST, PAPER_TASKS, REST_TO_REST, MotionTask
from passive_arm.trajectory import JointMotion, Plan, PlanSample

__all__ = [
    "BUNDLED_ROBOTS",
    "MOTION_TO_REST",
    "PAPER_TASKS",
    "PLAN_COLUMNS",
    "REST_TO_REST",
    "Arm",
    "ArmSingularityError",
    "ArmStructureError",
    "CompensatorSignError",
    "InvalidDurationError",
    "InvalidSamplesError",
    "JointMotion",
    "LinkMotion",
    "LinkState",
    "MotionTask",
    "NonFiniteInputError",
    "OutputPathError",
    "PassiveArmError",
    "Plan",
    "PlanSample",
    "PlanSummary",
    "SingularityError",
    "URDFNotFoundError",
    "URDFParseError",
    "UnknownRobotError",
    "WorkspaceError",
    "flat_outputs",
    "forward_dynamics",
    "inverse_dynamics",
    "linearizing_torques",
    "link_from_flat",
    "load_arm",
    "plan_motion",
    "summarize",
    "write_plan_csv",
]
