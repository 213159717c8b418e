"""Errors of URDF files, and of arms that are not a planar chain with a passive rotational last
joint."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from passive_arm.exceptions.base import PassiveArmError, shown


class UnknownRobotError(PassiveArmError, ValueError):
    """An arm was asked for by a name that is neither bundled nor a preset."""

    def __init__(self, name: str, names: Sequence[str]) -> None:
        self.name = name
        self.names = tuple(names)
        super().__init__(
            f"unknown robot '{name}'; robots are {', '.join(self.names)} "
            "(or pass the path of your own URDF)"
        )


class URDFNotFoundError(PassiveArmError, FileNotFoundError):
    """The URDF path does not point to a readable file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        super().__init__(f"URDF file '{path}' does not exist or is not a file; check the path")


class URDFParseError(PassiveArmError, ValueError):
    """The URDF file exists but cannot be read as a robot description."""

    def __init__(self, path: Path, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(
            f"cannot read URDF '{path}': {reason}; check that it is a valid URDF (XML) file"
        )


class URDFValueError(URDFParseError):
    """A number in a URDF that is not finite, a zero joint axis, or another unusable value."""

    def __init__(self, path: Path, element: str, value: str, rule: str) -> None:
        self.element = element
        self.value = value
        super().__init__(path, f"{element} is '{value}', {rule}")


class LockValueError(PassiveArmError, ValueError):
    """A locked joint's value lies outside the joint's URDF limits."""

    def __init__(self, joint: str, value: float, lower: float, upper: float, unit: str) -> None:
        self.joint = joint
        self.value = value
        self.lower = lower
        self.upper = upper
        super().__init__(
            f"lock value of '{joint}' is {value:g} {unit}, outside its URDF limits "
            f"[{lower:g}, {upper:g}] {unit}; give a value within them"
        )


class URDFDynamicsWarning(UserWarning):
    """A joint of the arm declares damping or friction, which the plan does not model."""


class ArmStructureError(PassiveArmError, ValueError):
    """The model is not a planar three-joint arm with a passive rotational last joint."""


class NotPlanarError(ArmStructureError):
    """A chosen joint does not act in the plane of the passive joint."""

    def __init__(self, joint: str, kind: str, normal: Sequence[float]) -> None:
        self.joint = joint
        self.normal = tuple(float(v) for v in normal)
        relation = "parallel" if kind == "revolute" else "perpendicular"
        axis = [round(v, 6) for v in self.normal]
        self.detail = f"the axis of {kind} joint '{joint}' is not {relation} to the passive "
        self.detail += f"joint's axis {axis}"
        super().__init__(f"{self.detail}; the joints must act in one plane")


class LockBreaksPlaneError(NotPlanarError):
    """The arm is planar with its locked joints at zero but not at the values given."""

    def __init__(
        self, locks: Mapping[str, float], units: Mapping[str, str], cause: NotPlanarError
    ) -> None:
        self.locks = dict(locks)
        self.joint, self.normal, self.detail = cause.joint, cause.normal, cause.detail
        shown_locks = " and ".join(
            f"'{name}' at {value:g} {units[name]}" for name, value in self.locks.items()
        )
        one = len(self.locks) == 1
        ArmStructureError.__init__(
            self,
            f"locking {shown_locks} takes the joints out of one plane ({self.detail}), while "
            f"with {'it' if one else 'them'} at 0 the arm is planar; lock "
            f"{'it at a value that keeps' if one else 'them at values that keep'} the three "
            "joints in one plane, such as 0",
        )


class URDFSourceError(PassiveArmError, TypeError):
    """``load_arm`` was given something other than a bundled name or the path of a URDF file."""

    def __init__(self, value: object) -> None:
        self.value = value
        if isinstance(value, str) and value.lstrip().startswith("<"):
            got = "URDF text; write it to a file and pass its path"
        else:
            got = f"{shown(value)} ({type(value).__name__}); pass a str or a pathlib.Path"
        super().__init__(f"expected a bundled robot name or the path of a URDF file, got {got}")


class InertiaError(PassiveArmError, ValueError):
    """A link's mass or inertia is not physical."""

    def __init__(self, link: str, problem: str) -> None:
        self.link = link
        self.problem = problem
        super().__init__(f"link '{link}' {problem}; fix its <inertial> in the URDF")


class UnknownJointError(PassiveArmError, ValueError):
    """A joint was named that the model does not have (or that cannot play that role)."""

    def __init__(self, name: str, role: str, choices: tuple[str, ...]) -> None:
        self.name = name
        self.role = role
        self.choices = choices
        super().__init__(
            f"unknown {role} joint '{name}'; the candidates are {', '.join(choices) or 'none'}"
        )
