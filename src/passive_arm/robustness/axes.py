"""The robustness benchmark's axes: one real-arm condition each, from none to severe.

After RealAIGym's robustness benchmark (dfki-ric-underactuated-lab/double_pendulum,
``leaderboard/*/robustness_v2``): each axis varies one condition in equal steps while the others
stay nominal. The ranges are the issue's for the paper's 3R arm; a range that is physical is
scaled to another arm's own size, so that a light passive link (the UR5's wrist, m3 d3 = 0.018
kg m against the 3R arm's 0.5) is not asked to survive 28 times the 3R arm's friction:

* passive-joint friction (viscous, dry) by m3 d3 / 0.5 kg m,
* actuated-joint torques (dry friction, torque noise, pushes) by the plan's peak |tau1| / 107 N m,
* rotor inertia by the arm's M11 at the plan's start / 16.5 kg m^2,

the 3R arm's values in the paper's rest-to-rest plan. A level of an axis is a
:class:`Conditions`: the plant's options (:func:`~passive_arm.plants.make_plant`) and the
controller's (its sensing and latency).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from passive_arm.plants import Push
from passive_arm.plants.errors import smallest_K_scale
from passive_arm.trajectory import Plan

REFERENCE_M3D3 = 0.5
"""m3 d3 [kg m] of the 3R arm's passive link, the reference of the passive ranges."""
REFERENCE_TORQUE = 107.0
"""Peak |tau1| [N m] of the paper's rest-to-rest plan on the 3R arm: the torque ranges'
reference."""
REFERENCE_INERTIA = 16.46
"""M11 [kg m^2] of the 3R arm at that plan's start, the rotor-inertia range's reference."""


@dataclass(frozen=True)
class Conditions:
    """One level of one axis: ``plant`` options of :func:`~passive_arm.plants.make_plant` and
    ``controller`` options of :func:`~passive_arm.controllers.make_controller`."""

    plant: dict[str, Any] = field(default_factory=dict)
    controller: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Axis:
    """An axis: its ``name``, the ``unit`` of its ``values`` (the steps, already scaled to the
    arm), the ``scale`` applied to the 3R arm's range, and how a value becomes conditions."""

    name: str
    unit: str
    values: tuple[float, ...]
    scale: float
    kind: str

    def conditions(self, value: float, seed: int, plan: Plan, period: float) -> Conditions:
        """The plant's and the controller's options at ``value`` (``seed``: random pushes)."""
        k = self.kind
        if k in ("mass_scale", "K_scale", "passive_damping", "rotor_inertia"):
            return Conditions({k: value})
        if k == "passive_friction":
            return Conditions({"friction": (0.0, 0.0, value)})
        if k == "actuated_friction":
            return Conditions({"friction": (value, value, 0.0)})
        if k == "encoder":
            return Conditions({"encoder_counts": round(value)}, {"measurements": "positions"})
        if k == "velocity_noise":  # the controller told its sensor's noise, as of its latency
            told = {"velocity_noise": value} if value > 0.0 else {}
            return Conditions({"noise": (0.0, value)}, told)
        if k == "torque_noise":
            return Conditions({"torque_noise": value})
        if k == "actuator_response":
            return Conditions({"actuator_response": value})
        if k == "latency":
            periods = round(value / period)
            return Conditions({"delay": periods}, {"latency": periods})
        return Conditions({"pushes": pushes(value, seed, plan.duration)})


def pushes(amplitude: float, seed: int, duration: float, count: int = 2) -> tuple[Push, ...]:
    """``count`` torque pulses of |``amplitude``| [N m] with random signs, each on joint 1 or 2,
    lasting U(50, 100) ms, one starting at a random time in each of ``count`` equal slots of
    [0.1 T, 0.8 T] (so that they never overlap)."""
    if amplitude == 0.0:
        return ()
    rng = np.random.default_rng([seed, 77])
    slot = 0.7 * duration / count
    out = []
    for k in range(count):
        start = 0.1 * duration + slot * (k + float(rng.uniform(0.0, 0.8)))
        sign = 1.0 if rng.random() < 0.5 else -1.0
        joint = 1 + int(rng.integers(2))
        out.append(Push(start, float(rng.uniform(0.05, 0.1)), joint, sign * amplitude))
    return tuple(out)


def benchmark_axes(plan: Plan, steps: int = 21) -> tuple[Axis, ...]:
    """The axes for ``plan``'s arm, ``steps`` levels each (the issue's 21), scaled to it."""
    arm = plan.arm
    passive = arm.m3 * arm.d3 / REFERENCE_M3D3
    torque = float(np.abs(plan.torques(plan.times(2001))[:, 0]).max()) / REFERENCE_TORQUE
    inertia = float(arm.mass_matrix(plan.joints([0.0]).q[0])[0, 0]) / REFERENCE_INERTIA

    def line(low: float, high: float, scale: float = 1.0) -> tuple[float, ...]:
        return tuple((scale * np.linspace(low, high, steps)).tolist())

    counts = tuple((2.0 ** np.linspace(20.0, 12.0, steps)).round().tolist())
    torque_unit = "N m" if arm.joint_types[0] == "R" else "N"
    return (
        Axis("mass scale", "", line(0.75, 1.25), 1.0, "mass_scale"),
        Axis("K scale", "", line(0.8, 1.2), 1.0, "K_scale"),
        Axis("passive damping", "N m s/rad", line(0.0, 0.05, passive), passive, "passive_damping"),
        Axis("passive dry friction", "N m", line(0.0, 0.05, passive), passive, "passive_friction"),
        Axis(
            "actuated dry friction",
            torque_unit,
            line(0.0, 5.0, torque),
            torque,
            "actuated_friction",
        ),
        Axis("rotor inertia", "kg m^2", line(0.0, 0.1, inertia), inertia, "rotor_inertia"),
        Axis("encoder counts", "per revolution", counts, 1.0, "encoder"),
        Axis("velocity noise", "rad/s", line(0.0, 0.1), 1.0, "velocity_noise"),
        Axis("torque noise", torque_unit, line(0.0, 2.0, torque), torque, "torque_noise"),
        Axis("actuator response", "", line(2.0, 0.1), 1.0, "actuator_response"),
        Axis("latency", "s", line(0.0, 0.02), 1.0, "latency"),
        Axis("pushes", torque_unit, line(5.0, 20.0, torque), torque, "pushes"),
    )


K_SCALE_FLOOR = 1.05
"""The combined draws' K scale stays above this times
:func:`~passive_arm.plants.errors.smallest_K_scale` (the 3R arm's rod: d3 / K = 0.75, under the
hostile draw's 1 - 0.4)."""
SEVERITIES: tuple[str, ...] = ("moderate", "hostile")
"""How far the combined Monte Carlo draws each axis: ``moderate`` up to half way to its most
severe level, ``hostile`` up to twice it (masses x 1 +- 0.5, K x 1 +- 0.4, 2^10 encoder counts,
40 ms of latency, pushes of 50 N m on the 3R arm's scale)."""


def combined_conditions(
    axes: tuple[Axis, ...],
    rng: np.random.Generator,
    plan: Plan,
    period: float,
    seed: int,
    severity: str = "moderate",
) -> Conditions:
    """One plant of the combined Monte Carlo: every axis at once, each at a level drawn
    uniformly up to its share of the range (:data:`SEVERITIES`)."""
    hostile = severity == "hostile"
    plant: dict[str, Any] = {"friction": [0.0, 0.0, 0.0]}
    controller: dict[str, Any] = {}
    for axis in axes:
        first, last = axis.values[0], axis.values[-1]
        if axis.kind in ("mass_scale", "K_scale"):  # centred on 1: either side
            spread = (
                {"mass_scale": 0.5, "K_scale": 0.4}[axis.kind] if hostile else 0.25 * (last - first)
            )
            low = 1.0 - spread
            if axis.kind == "K_scale":  # a link whose K is below d3 would need I3 < 0
                low = max(low, K_SCALE_FLOOR * smallest_K_scale(plan.arm))
            value = float(rng.uniform(low, 1.0 + spread))
        elif axis.kind == "encoder":
            value = float(2.0 ** rng.uniform(10.0 if hostile else 16.0, 20.0))
        elif axis.kind == "actuator_response":
            value = float(rng.uniform(0.1, 2.0) if hostile else rng.uniform(0.55, 1.5))
        elif axis.kind == "pushes":
            value = float(rng.uniform(0.0, 50.0 * axis.scale if hostile else last))
        else:
            value = first + float(rng.uniform(0.0, 2.0 if hostile else 0.5)) * (last - first)
        found = axis.conditions(value, seed, plan, period)
        for key, item in found.plant.items():
            if key == "friction":
                plant["friction"] = [a + b for a, b in zip(plant["friction"], item, strict=True)]
            else:
                plant[key] = item
        controller.update(found.controller)
    plant["friction"] = tuple(plant["friction"])
    if controller.get("measurements") == "positions":  # no velocity measured: none to filter
        controller.pop("velocity_noise", None)
    return Conditions(plant, controller)
