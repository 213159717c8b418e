"""Identify an arm from a recorded run: its base inertial parameters, joint friction and K (D15).

``passive_arm.identify(arm, run)`` (this module is callable: it is :func:`identify`) fits the
run's torques by least squares on Pinocchio's joint-torque regressor, restricted to the base
parameters (:mod:`~.base_parameters`), with a viscous and a Coulomb term per joint, the passive
joint's included. The passive joint's equations have zero torque, which ties the passive link's
parameters to the other links' without a torque sensor on it. Velocities and accelerations come
from the recorded positions by a zero-phase filter (:mod:`~.filtering`). What the data leave
open is taken from the URDF (:mod:`~.physical`); the result (:class:`Identification`) gives the
arm to plan with (``.arm``, or ``arm.with_parameters(result.parameters)``) and writes its URDF.

:func:`excitation_plan` gives a motion of the actuated joints that determines the parameters
well, to record on the arm (:func:`sine_sweep` the naive one to compare with);
:func:`record_excitation` records it on a simulated plant; :func:`with_friction_compensation`
adds the identified actuated friction to any controller's torques.
"""

from __future__ import annotations

import sys
import types
from typing import Any

import numpy as np

from passive_arm._numbers import arm_of, real
from passive_arm.exceptions import InvalidNumberError, InvalidTypeError, MissingJointError
from passive_arm.identify.base_parameters import BaseParameters, base_parameters
from passive_arm.identify.compensation import with_friction_compensation
from passive_arm.identify.excitation import ExcitationPlan, SineSweep, excitation_plan, sine_sweep
from passive_arm.identify.filtering import DEFAULT_CUTOFF, ZeroPhaseFilter
from passive_arm.identify.fit import MIN_SPEED, Fit, equations, fit
from passive_arm.identify.physical import complete, consistent, plane_axes
from passive_arm.identify.recording import record_excitation
from passive_arm.identify.regressor import FRICTION, inertial_parameters
from passive_arm.identify.result import Estimate, Identification
from passive_arm.model import Arm
from passive_arm.recordings.run import DEFAULT_JOINT_NAMES, RecordedRun, uniformly_sampled


def identify(
    arm: Arm,
    run: RecordedRun,
    smoothing: ZeroPhaseFilter | float | None = DEFAULT_CUTOFF,
    min_speed: float = MIN_SPEED,
    torque_delay: float | None = None,
) -> Identification:
    """Identify ``arm`` (its URDF: the structure, and the prior for what the data leave open)
    from ``run``'s positions and actuated torques alone (its velocities, if any, are not used).

    ``smoothing`` is the zero-phase filter, or its cutoff [Hz] (None: no smoothing, for exact
    runs); ``min_speed`` [rad/s or m/s] the joint speed below which a joint's equation is left
    out (its Coulomb term's sign is unknown there); ``torque_delay`` [s] how long after it is
    logged a torque acts on average (default: half the run's period, a zero-order hold's). A run
    sampled unevenly is first resampled onto its mean period (linear interpolation).

    Raises :class:`~passive_arm.exceptions.MissingJointError` for a run of other joints,
    :class:`~passive_arm.exceptions.RunTooShortError` for one too short for the filter,
    :class:`~passive_arm.exceptions.PoorExcitationError` when it does not determine the base
    parameters (``passive-arm excite`` gives a motion that does).
    """
    arm = arm_of(arm)
    if not isinstance(run, RecordedRun):
        raise InvalidTypeError(
            "run", run, "a RecordedRun", "read one with passive_arm.recordings.read_run(path, arm)"
        )
    if run.joint_names not in (DEFAULT_JOINT_NAMES, arm.joint_names):
        missing = [name for name in arm.joint_names if name not in run.joint_names]
        raise MissingJointError(run.source, missing or list(arm.joint_names), run.joint_names)
    chosen = smoothing if isinstance(smoothing, ZeroPhaseFilter) else ZeroPhaseFilter(smoothing)
    speed = real("min_speed", min_speed, "rad/s or m/s")
    if not (np.isfinite(speed) and speed >= 0.0):
        raise InvalidNumberError("min_speed", min_speed, "rad/s or m/s, zero or more")
    run = uniformly_sampled(run)
    delay = 0.5 * run.period if torque_delay is None else real("torque_delay", torque_delay, "s")
    if not (np.isfinite(delay) and 0.0 <= delay < 0.1 * run.duration):
        raise InvalidNumberError("torque_delay", torque_delay, "s, zero or more, short")
    base = base_parameters(arm)
    fitted = fit(equations(arm, run, base, chosen, speed, delay), (*base.names(), *FRICTION))
    return identification(arm, base, fitted, chosen, run.source)


def identification(
    arm: Arm, base: BaseParameters, fitted: Fit, smoothing: ZeroPhaseFilter, source: str
) -> Identification:
    """The :class:`Identification` of a fit: the bodies completed from the URDF and made
    physical where the data allow (D15)."""
    r = base.count
    prior = inertial_parameters(arm)
    completion = complete(base, fitted.values[:r], prior)
    normals = plane_axes(arm)[:, 2]
    inertial, problems = consistent(completion.parameters, prior, normals)
    covariance = completion.gain @ fitted.covariance[:r, :r] @ completion.gain.T
    return Identification(arm, base, fitted, inertial, covariance, problems, smoothing, source)


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`identify` (``passive_arm.identify(arm, run)``)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Identification:
        return identify(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

__all__ = [
    "BaseParameters",
    "Estimate",
    "ExcitationPlan",
    "Identification",
    "SineSweep",
    "ZeroPhaseFilter",
    "base_parameters",
    "excitation_plan",
    "identify",
    "record_excitation",
    "sine_sweep",
    "with_friction_compensation",
]
