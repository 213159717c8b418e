"""Errors for recorded runs (CSV files, ROS 2 bags) and for the identification made from them."""

from __future__ import annotations

from collections.abc import Sequence

from passive_arm.exceptions.base import PassiveArmError


class RecordingError(PassiveArmError, ValueError):
    """A recorded run (a file or arrays) that cannot be used as one; ``source`` names it."""

    def __init__(self, source: str, problem: str, remedy: str) -> None:
        self.source = source
        self.problem = problem
        where = f"'{source}'" if source else "the run"
        super().__init__(f"{where}: {problem}; {remedy}")


class MissingJointError(RecordingError):
    """The recording does not hold every joint of the arm (matched by the URDF's names)."""

    def __init__(self, source: str, missing: Sequence[str], found: Sequence[str]) -> None:
        self.missing = tuple(missing)
        self.found = tuple(found)
        shown_found = ", ".join(f"'{n}'" for n in self.found) or "none"
        super().__init__(
            source,
            f"no joint named {', '.join(repr(n) for n in self.missing)} (the recording's joints: "
            f"{shown_found})",
            "record the arm's joints under their URDF names, or load the URDF whose names the "
            "recording uses",
        )


class RecordingColumnsError(RecordingError):
    """A CSV file whose header lacks the columns of a run."""

    def __init__(self, source: str, missing: Sequence[str], header: Sequence[str]) -> None:
        self.missing = tuple(missing)
        self.header = tuple(header)
        super().__init__(
            source,
            f"the header has no column {', '.join(self.missing)} (it has "
            f"{', '.join(self.header) or 'nothing'})",
            "write the header t,q1,q2,q3,[qd1,qd2,qd3,]tau1,tau2 (SI units, radians), or "
            "passive-arm's tracking CSV",
        )


class NonMonotonicTimeError(RecordingError):
    """The times of a run do not increase strictly."""

    def __init__(self, source: str, index: int, before: float, after: float) -> None:
        self.index = index
        self.before = before
        self.after = after
        super().__init__(
            source,
            f"time does not increase at sample {index}: t = {before!r} s then {after!r} s",
            "sort the samples by time and drop repeated ones",
        )


class NonFiniteRecordingError(RecordingError):
    """A value of a run is NaN or infinite."""

    def __init__(self, source: str, column: str, index: int, time: float | None) -> None:
        self.column = column
        self.index = index
        self.time = time
        at = f" (t = {time!r} s)" if time is not None else ""
        super().__init__(
            source,
            f"{column} is not a finite number at sample {index}{at}",
            "drop or repair the samples where the log has gaps",
        )


class RunTooShortError(RecordingError):
    """A run too short for what is asked of it (identification needs many samples)."""

    def __init__(self, source: str, what: str, needed: str) -> None:
        self.what = what
        self.needed = needed
        super().__init__(
            source,
            f"{what}, but {needed}",
            "record a longer run (passive-arm excite writes a 20 s excitation motion)",
        )


class RecordingFormatError(RecordingError):
    """A file that is not a run in any format passive-arm reads or writes, or a bag without the
    topic asked for."""


class PoorExcitationError(PassiveArmError, ValueError):
    """The run does not move the arm enough to determine its base parameters: the regressor's
    columns are (nearly) dependent."""

    def __init__(self, condition: float, parameters: Sequence[str]) -> None:
        self.condition = condition
        self.parameters = tuple(parameters)
        super().__init__(
            f"the run does not determine {', '.join(self.parameters)} (the regressor's condition "
            f"number is {condition:.3g}); record a run of an excitation motion "
            "(passive_arm.identify.excitation_plan, passive-arm excite) that moves every joint, "
            "both ways"
        )


class InconsistentParametersError(PassiveArmError, ValueError):
    """Identified values that no rigid body has (a negative mass, an inertia that is not positive
    definite or breaks the triangle inequality)."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = tuple(problems)
        super().__init__(
            f"the identified parameters are not physically consistent: {'; '.join(self.problems)}"
            "; record a longer or richer excitation run, or check the URDF's centres of mass, "
            "which fill in what the data do not determine"
        )
