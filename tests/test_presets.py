"""Real arms by name: every preset loads offline from example-robot-data and plans its demo task
with zero passive torque, as the bundled arms do."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import CompensatorSignError, WorkspaceError, load_arm, plan_motion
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


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_default_xi_with_gravity_starts_a_hanging_link_without_falling(name: str) -> None:
    """Without xi, a plan of a hanging link takes -e.g at both ends: the centre of percussion
    starts and ends without acceleration (y_ddot = gamma e + g = 0), where the paper's -0.1 starts
    it falling at nearly g."""
    arm = load_arm(name)
    task = preset_task(arm)
    plan = plan_motion(arm, task.start, task.goal, task.duration)
    g = float(np.linalg.norm(arm.gravity))
    assert plan.xi == pytest.approx((-g, -g))
    ends = plan.flat([0.0, task.duration])
    assert np.allclose(ends[:, 2], 0.0, atol=1e-9)
    with pytest.raises(WorkspaceError):  # with the paper's value the link falls out of reach
        plan_motion(arm, task.start, task.goal, task.duration, xi=(-0.1, -0.1))


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
def test_no_default_xi_serves_a_link_across_gravity(capsys: pytest.CaptureFixture[str]) -> None:
    arm = load_arm("ur5")
    task = preset_task(arm)
    across = (task.start.x, task.start.y, 0.0)  # the link horizontal: -e.g = 0
    with pytest.raises(CompensatorSignError, match=r"the default xi = -e\.g") as caught:
        plan_motion(arm, across, task.goal, task.duration)
    assert "is 0 at the start and -9.81 at the goal [m/s^2]; pass xi (--xi XI_S XI_G)" in str(
        caught.value
    )
    argv = ["plan", "--robot", "ur5", "--start", f"{task.start.x}", f"{task.start.y}", "0"]
    argv += ["--goal", f"{task.goal.x}", f"{task.goal.y}", "-90", "--duration", "4"]
    assert main(argv) == 2
    assert "the default xi = -e.g (zero base acceleration along the link" in capsys.readouterr().err
    argv[argv.index("0")] = "-90"
    assert main(argv) == 0


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_plan_on_a_preset_defaults_to_its_demo_task(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """`plan --robot NAME` alone plans the preset's demo task (the paper's start lies outside a
    real arm's reach); with gravity off there is no hanging link and the paper's task is the
    default again, refused with the workspace named."""
    assert main(["plan", "--robot", name]) == 0
    task = preset_task(load_arm(name))
    assert f"{name} (RRR), T = {task.duration:g} s" in capsys.readouterr().out
    assert main(["plan", "--robot", name, "--gravity", "off"]) == 2
    assert "(0.5, 1) m in the plane frame (arm.plane) is outside the workspace" in (
        capsys.readouterr().err
    )
