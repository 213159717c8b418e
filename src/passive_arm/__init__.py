"""passive-arm: plan and control planar arms whose last joint is passive (De Luca and Oriolo, 2000).

Data flow: URDF -> :func:`load_arm` (Pinocchio model) -> :func:`plan_motion` (flat outputs, degree-7
polynomials) -> :class:`Plan` (link motion, joint trajectory, RNEA torques) -> :func:`track`
(a controller of :mod:`passive_arm.controllers` on a plant of :mod:`passive_arm.plants`)
-> CSV and figures.
"""

from passive_arm.batch import BatchResult, simulate_batch
from passive_arm.controllers import (
    Controller,
    FlatController,
    FlatTrackingController,
    Gains,
    Guard,
    RobustController,
    make_controller,
)
from passive_arm.dynamics import forward_dynamics, inverse_dynamics
from passive_arm.events import Event, EventKind, Mode
from passive_arm.exceptions import (
    ArmSingularityError,
    ArmStructureError,
    CompensatorSignError,
    ControllerStateError,
    InertiaError,
    InfeasibleTimingError,
    InitialStateError,
    InvalidControllerOptionError,
    InvalidControllerSettingError,
    InvalidDurationError,
    InvalidGainsError,
    InvalidGuardError,
    InvalidMarginError,
    InvalidMeasurementError,
    InvalidModeError,
    InvalidPlantError,
    InvalidSamplesError,
    InvalidTimeStepError,
    NonFiniteInputError,
    OptimizationError,
    OutputPathError,
    PassiveArmError,
    SingularityError,
    TimingOptionsError,
    UnknownControllerError,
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
from passive_arm.plants import (
    MeasurementNoise,
    PinocchioPlant,
    Plant,
    TorqueLimits,
    make_plant,
)
from passive_arm.robots import BUNDLED_ROBOTS
from passive_arm.simulation import (
    TrackingResult,
    simulate,
    simulate_continuous,
    simulate_open_loop,
)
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
    "Controller",
    "ControllerStateError",
    "Event",
    "EventKind",
    "FlatController",
    "FlatTrackingController",
    "Gains",
    "Guard",
    "InertiaError",
    "InfeasibleTimingError",
    "InitialStateError",
    "InvalidControllerOptionError",
    "InvalidControllerSettingError",
    "InvalidDurationError",
    "InvalidGainsError",
    "InvalidGuardError",
    "InvalidMarginError",
    "InvalidMeasurementError",
    "InvalidModeError",
    "InvalidPlantError",
    "InvalidSamplesError",
    "InvalidTimeStepError",
    "JointMotion",
    "LinkMotion",
    "LinkState",
    "MeasurementNoise",
    "Mode",
    "MotionTask",
    "NonFiniteInputError",
    "OptimizationError",
    "OptimizedPlan",
    "OutputPathError",
    "PassiveArmError",
    "PhasedPlan",
    "PinocchioPlant",
    "Plan",
    "PlanSample",
    "PlanSummary",
    "Plant",
    "RobustController",
    "Segment",
    "SingularityError",
    "TimedPlan",
    "TimingOptionsError",
    "TorqueLimits",
    "TrackingResult",
    "URDFNotFoundError",
    "URDFParseError",
    "UnknownControllerError",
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
    "make_controller",
    "make_plant",
    "optimize_compensator",
    "plan_motion",
    "plan_phases",
    "pure_translation",
    "shortest_duration",
    "simulate",
    "simulate_batch",
    "simulate_continuous",
    "simulate_open_loop",
    "summarize",
    "track",
    "write_plan_csv",
]
