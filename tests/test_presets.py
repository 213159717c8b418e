"""Real arms by name: every preset loads offline from example-robot-data and plans its demo task
with zero passive torque, as the bundled arms do."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import load_arm
from passive_arm.cli import main
from passive_arm.presets import PRESETS, ROBOT_NAMES
from passive_arm.tasks import preset_task

PASSIVE_TORQUE_BOUND = 1e-8  # relative to the plan's largest actuated torque


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_preset_demo_has_zero_passive_torque(name: str) -> None:
    arm = load_arm(name)
    preset = PRESETS[name]
    assert arm.name == name
    assert arm.joint_names == (*preset.actuated, preset.passive)
    plan = preset_task(arm).plan(arm)
    tau = plan.sample(plan.times(2001)).tau
    scale = float(np.abs(tau[:, :2]).max())
    assert scale > 1.0  # the actuated joints hold the arm against gravity
    assert float(np.abs(tau[:, 2]).max()) < PASSIVE_TORQUE_BOUND * scale


def test_presets_follow_the_bundled_arms_in_the_names() -> None:
    assert ROBOT_NAMES == ("ppr", "prr", "rpr", "rrr", "panda", "ur3", "ur5", "ur10")


def test_cli_plans_on_a_preset(capsys: pytest.CaptureFixture[str]) -> None:
    arm = load_arm("panda")
    task = preset_task(arm)
    ends = [f"{v:.6f}" for s in (task.start, task.goal) for v in (s.x, s.y, -90.0)]
    argv = ["plan", "--robot", "panda", "--start", *ends[:3], "--goal", *ends[3:]]
    argv += ["--duration", "4", "--xi", "-9.81", "-9.81", "--eta", "0", "0"]
    assert main(argv) == 0
    assert "panda (RRR), T = 4 s" in capsys.readouterr().out
