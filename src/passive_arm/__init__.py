"""passive-arm: plan and control planar arms whose last joint is passive (De Luca and Oriolo, 2000).

Data flow: URDF -> :func:`load_arm` (Pinocchio model) -> :func:`plan_motion` (flat outputs, degree-7
polynomials) -> :class:`Plan` (link motion, joint trajectory, RNEA torques) -> :func:`track`
(dynamic feedback controller, ABA simulation) -> CSV and figures.
"""

from passive_arm.batch import BatchResult, simulate_batch
from passive_arm.controller import FlatTrackingController, Gains
from passive_arm.dynamics import forward_dynamics, inverse_dynamics
from passive_arm.exceptions import (
    ArmSingularityError,
    ArmStructureError,
    CompensatorSignError,
    InertiaError,
    InfeasibleTimingError,
    InitialStateError,
    InvalidDurationError,
    InvalidGainsError,
    InvalidMarginError,
    InvalidSamplesError,
    InvalidTimeStepError,
    NonFiniteInputError,
    OptimizationError,
    OutputPathError,
    PassiveArmError,
    SingularityError,
    TimingOptionsError,
    UnknownJointError,
    UnknownRobotError,
    URDFNotFoundError,
    URDFParseError,
    ViewerUnavailableError,
    WorkspaceError,
)
from passive_arm.export import PLAN_COLUMNS, write_plan_csv
from passive_arm.flat import LinkMotion, LinkState, flat_outputs, link_from_flat
from passive_arm.linearization import linearizing_torques
from passive_arm.model import Arm, load_arm
from passive_arm.optimize import OptimizedPlan, optimize_compensator
from passive_arm.phases import PhasedPlan, Segment, plan_phases, pure_translation
from passive_arm.planner import plan_motion
from passive_arm.robots import BUNDLED_ROBOTS
from passive_arm.simulation import Event, Plant, TrackingResult, simulate, simulate_plant
from passive_arm.summary import PlanSummary, summarize
from passive_arm.tasks import (
    MOTION_TO_REST,
    PAPER_TASKS,
    REST_TO_REST,
    TRACKING_START,
    MotionTask,
)
from passive_arm.timing import TimedPlan, shortest_duration
from passive_arm.tracking import track
from passive_arm.trajectory import JointMotion, Plan, PlanSample

__all__ = [
    "BUNDLED_ROBOTS",
    "MOTION_TO_REST",
    "PAPER_TASKS",
    "PLAN_COLUMNS",
    "REST_TO_REST",
    "TRACKING_START",
    "Arm",
    "ArmSingularityError",
    "ArmStructureError",
    "BatchResult",
    "CompensatorSignError",
    "Event",
    "FlatTrackingController",
    "Gains",
    "InertiaError",
    "InfeasibleTimingError",
    "InitialStateError",
    "InvalidDurationError",
    "InvalidGainsError",
    "InvalidMarginError",
    "InvalidSamplesError",
    "InvalidTimeStepError",
    "JointMotion",
    "LinkMotion",
    "LinkState",
    "MotionTask",
    "NonFiniteInputError",
    "OptimizationError",
    "OptimizedPlan",
    "OutputPathError",
    "PassiveArmError",
    "PhasedPlan",
    "Plan",
    "PlanSample",
    "PlanSummary",
    "Plant",
    "Segment",
    "SingularityError",
    "TimedPlan",
    "TimingOptionsError",
    "TrackingResult",
    "URDFNotFoundError",
    "URDFParseError",
    "UnknownJointError",
    "UnknownRobotError",
    "ViewerUnavailableError",
    "WorkspaceError",
    "flat_outputs",
    "forward_dynamics",
    "inverse_dynamics",
    "linearizing_torques",
    "link_from_flat",
    "load_arm",
    "optimize_compensator",
    "plan_motion",
    "plan_phases",
    "pure_translation",
    "shortest_duration",
    "simulate",
    "simulate_batch",
    "simulate_plant",
    "summarize",
    "track",
    "write_plan_csv",
]
