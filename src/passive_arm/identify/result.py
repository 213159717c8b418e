"""What an identification found: base parameters, friction, every body's parameters and K, with
standard errors, and which values the data determine (D15)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import InconsistentParametersError
from passive_arm.identify.base_parameters import BaseParameters
from passive_arm.identify.filtering import ZeroPhaseFilter
from passive_arm.identify.fit import Fit
from passive_arm.identify.physical import plane_axes
from passive_arm.identify.regressor import FRICTION, body_inertias, inertial_parameters
from passive_arm.model import Arm, ArmParameters, JointFriction

Array = NDArray[np.float64]


class Estimate(NamedTuple):
    """One identified quantity: its ``value``, ``standard_error`` (None where the data do not
    determine it and the value is the URDF's, completed as D15 says), the URDF's ``prior`` value,
    and its ``unit``."""

    name: str
    value: float
    standard_error: float | None
    prior: float
    unit: str

    @property
    def determined(self) -> bool:
        """Whether the data determine this value."""
        return self.standard_error is not None

    def line(self) -> str:
        """One row of the printed table."""
        error = "not determined" if self.standard_error is None else f"+- {self.standard_error:.3g}"
        return f"{self.name:<34} {self.value:>12.6g} {error:<16} {self.prior:>12.6g}  {self.unit}"


@dataclass(frozen=True)
class Identification:
    """The result of :func:`passive_arm.identify.identify` on ``nominal`` (the URDF's arm).

    ``base`` and ``fit`` hold the base parameters and the friction as fitted, with their
    covariance and the regressor's condition number; ``inertial`` the 30 parameters of the
    three bodies (D15: what the data leave open taken from the URDF) and ``covariance`` theirs;
    ``problems`` what is not physical (empty when every body is a rigid body's).
    """

    nominal: Arm = field(repr=False)
    base: BaseParameters = field(repr=False)
    fit: Fit = field(repr=False)
    inertial: Array = field(repr=False)
    covariance: Array = field(repr=False)
    problems: tuple[str, ...]
    smoothing: ZeroPhaseFilter
    source: str = ""

    @property
    def condition(self) -> float:
        """The condition number of the weighted, column-normalized regressor."""
        return self.fit.condition

    @property
    def joint_friction(self) -> JointFriction:
        """The identified viscous and Coulomb friction of the three joints, a negative value
        (no friction, within the noise) taken as 0."""
        b1, b2, b3, f1, f2, f3 = (max(float(v), 0.0) for v in self.fit.values[self.base.count :])
        return JointFriction((b1, b2, b3), (f1, f2, f3))

    @property
    def parameters(self) -> ArmParameters:
        """The identified bodies and friction, for :meth:`~passive_arm.model.Arm.with_parameters`;
        refused with :class:`~passive_arm.exceptions.InconsistentParametersError` when a body
        is not physical."""
        if self.problems:
            raise InconsistentParametersError(self.problems)
        return ArmParameters(body_inertias(self.inertial), self.joint_friction)

    @cached_property
    def arm(self) -> Arm:
        """The identified arm, to plan and track with (the URDF's everything else)."""
        return self.nominal.with_parameters(self.parameters, f"{self.nominal.name}-identified")

    @property
    def K(self) -> Estimate:
        """The passive link's K = (I3 + m3 d3^2) / (m3 d3) [m], from its in-plane inertia about
        the passive joint and its first moment (both determined by the passive joint's
        equations), with its standard error by the delta method."""
        inertia, moment = _passive_functionals(self.nominal)
        numerator = float(inertia @ self.inertial)
        first = moment @ self.inertial
        size = float(np.linalg.norm(first))
        value = numerator / size
        gradient = inertia / size - numerator * (first @ moment) / size**3
        error = math.sqrt(max(float(gradient @ self.covariance @ gradient), 0.0))
        determined = self.base.determines(inertia) and all(self.base.determines(m) for m in moment)
        return Estimate("K", value, error if determined else None, self.nominal.K, "m")

    def estimates(self) -> tuple[Estimate, ...]:
        """Every reported quantity: the base parameters, the friction, each body's mass, first
        moment in the plane and inertia about its joint axis, and K."""
        out = []
        base_values = self.fit.values[: self.base.count]
        base_errors = np.sqrt(np.diag(self.fit.covariance))
        prior_base = self.base.of(inertial_parameters(self.nominal))
        for k, name in enumerate(self.base.names()):
            out.append(
                Estimate(
                    name, float(base_values[k]), float(base_errors[k]), float(prior_base[k]), "base"
                )
            )
        friction = self.nominal.joint_friction
        priors = [*friction.damping, *friction.friction]
        for k, label in enumerate(FRICTION):
            j = self.base.count + k
            unit = _friction_unit(self.nominal, k)
            out.append(
                Estimate(
                    label, float(self.fit.values[j]), float(base_errors[j]), float(priors[k]), unit
                )
            )
        prior = inertial_parameters(self.nominal)
        for name, direction, unit in _body_functionals(self.nominal):
            value, error = float(direction @ self.inertial), None
            if self.base.determines(direction):
                error = math.sqrt(max(float(direction @ self.covariance @ direction), 0.0))
            out.append(Estimate(name, value, error, float(direction @ prior), unit))
        out.append(self.K)
        return tuple(out)

    def lines(self) -> list[str]:
        """The table of :meth:`estimates` with a heading, the fit's quality and any problem."""
        fit = self.fit
        lines = [
            f"identified from {self.source or 'the run'}: {int(fit.rows.sum())} equations "
            f"(joints: {', '.join(str(int(r)) for r in fit.rows)}), condition number "
            f"{fit.condition:.3g}, residual rms {', '.join(f'{s:.3g}' for s in fit.scatter)} "
            "N m",
            f"{'quantity':<34} {'value':>12} {'std error':<16} {'URDF':>12}  unit",
        ]
        lines += [e.line() for e in self.estimates()]
        negative = [
            f"{name} = {value:.3g}"
            for name, value in zip(FRICTION, self.fit.values[self.base.count :], strict=True)
            if value < 0.0
        ]
        if negative:
            lines.append(f"negative friction taken as 0 (none): {', '.join(negative)}")
        lines += [f"not physical: {problem}" for problem in self.problems]
        return lines

    def write_urdf(self, path: str | Path) -> Path:
        """Write the URDF of the identified arm: the nominal URDF with the three moving links'
        inertials and the three joints' dynamics replaced, everything else as it was
        (:mod:`~passive_arm.identify.urdf_out`)."""
        from passive_arm.identify.urdf_out import write_identified_urdf

        return write_identified_urdf(self.nominal, self.parameters, path)


def _friction_unit(arm: Arm, k: int) -> str:
    prismatic = arm.joint_types[k % 3] == "P"
    if k < 3:
        return "N s/m" if prismatic else "N m s/rad"
    return "N" if prismatic else "N m"


def _in_plane_inertia(normal: Array) -> Array:
    """The coefficients (10,) of a body's n^T I_o n over its 10 parameters."""
    x, y, z = normal
    direction = np.zeros(10)
    direction[4:] = [x * x, 2 * x * y, y * y, 2 * x * z, 2 * y * z, z * z]
    return direction


def _body_functionals(arm: Arm) -> list[tuple[str, Array, str]]:
    """Each body's mass, first moment along the plane's x and y (joint frame at q = 0) and
    inertia about its joint axis, as linear functions (30,) of the parameters."""
    out = []
    for body, (u, v, n) in enumerate(plane_axes(arm)):
        offset = 10 * body
        for name, coefficients, unit in (
            ("m", np.eye(10)[0], "kg"),
            ("m c_x", np.r_[0.0, u, np.zeros(6)], "kg m"),
            ("m c_y", np.r_[0.0, v, np.zeros(6)], "kg m"),
            ("I about the joint axis", _in_plane_inertia(n), "kg m^2"),
        ):
            direction = np.zeros(30)
            direction[offset : offset + 10] = coefficients
            out.append((f"{name} of body {body + 1}", direction, unit))
    return out


def _passive_functionals(arm: Arm) -> tuple[Array, Array]:
    """The passive link's in-plane inertia about its joint (30,) and its first moment in the
    plane (2, 30), as linear functions of the parameters."""
    u, v, n = plane_axes(arm)[2]
    inertia = np.zeros(30)
    inertia[20:30] = _in_plane_inertia(n)
    moment = np.zeros((2, 30))
    moment[0, 21:24], moment[1, 21:24] = u, v
    return inertia, moment
