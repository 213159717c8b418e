"""The identification issue's goals, measured: identify the 3R arm from an excitation run
recorded on the MuJoCo plant with mass x1.2, K x0.9, passive damping 0.02 N m s/rad, dry friction
2, 2 and 0.02 N m, 2^17-count encoders and torque noise 0.5 N m (20 s at 1 kHz); then track the
paper's plan with the flat controller on that plant, planned on the nominal and on the identified
arm.

    python benchmarks/identification_goals.py            # prints the tables (a few minutes)
    python benchmarks/identification_goals.py --seeds 3  # the identification on three recordings
"""

from __future__ import annotations

import argparse
import time

import passive_arm
from passive_arm import REST_TO_REST, TRACKING_START, load_arm, make_controller, make_plant
from passive_arm.identify.compensation import with_friction_compensation
from passive_arm.identify.excitation import excitation_plan, sine_sweep
from passive_arm.identify.recording import record_excitation
from passive_arm.identify.regressor import inertial_parameters
from passive_arm.plants import PlantErrors, perturbed
from passive_arm.simulation import simulate
from passive_arm.tracking import initial_joints

NOMINAL = load_arm("rrr")
ERRORS = PlantErrors(mass_scale=1.2, K_scale=0.9, passive_damping=0.02, friction=(2.0, 2.0, 0.02))
SENSORS = {"torque_noise": 0.5, "encoder_counts": 2**17}


def plant(arm: passive_arm.Arm, seed: int, sensors: bool = True) -> passive_arm.Plant:
    return make_plant(arm, "mujoco", ERRORS, seed=seed, **(SENSORS if sensors else {}))


def identification_rows(
    arm: passive_arm.Arm, seeds: int
) -> list[passive_arm.identify.Identification]:
    start = time.perf_counter()
    motion = excitation_plan(arm, 20.0)
    sweep = sine_sweep(arm, 20.0)
    print(f"excitation: condition {motion.condition:.3g} (sine sweep {sweep.condition:.3g}), "
          f"{time.perf_counter() - start:.1f} s")  # fmt: skip
    found = []
    for seed in range(seeds):
        run = record_excitation(motion, plant(arm, seed))
        start = time.perf_counter()
        result = passive_arm.identify(arm, run)
        print(f"seed {seed}: identified in {time.perf_counter() - start:.2f} s")
        found.append(result)
    return found


def accuracy(arm: passive_arm.Arm, result: passive_arm.identify.Identification) -> dict[str, float]:
    truth = perturbed(arm, 1.2, 0.9)
    true, got = inertial_parameters(truth), result.inertial
    friction = result.joint_friction
    return {
        "K": result.K.value / truth.K - 1.0,
        "m1": got[0] / true[0] - 1.0,
        "m2": got[10] / true[10] - 1.0,
        "m3": got[20] / true[20] - 1.0,
        "mx1": got[1] / true[1] - 1.0,
        "mx2": got[11] / true[11] - 1.0,
        "mx3": got[21] / true[21] - 1.0,
        "b3": friction.damping[2] / 0.02 - 1.0,
        "f1": friction.friction[0] / 2.0 - 1.0,
        "f2": friction.friction[1] / 2.0 - 1.0,
        "f3": friction.friction[2] / 0.02 - 1.0,
        "b1 [N m s/rad]": result.fit.values[result.base.count],
        "b2 [N m s/rad]": result.fit.values[result.base.count + 1],
    }


def tracking(
    model: passive_arm.Arm,
    label: str,
    controller: str = "flat",
    compensate: bool = False,
    errors: PlantErrors = ERRORS,
) -> None:
    """The ``controller`` at 1 kHz on the plant (with ``errors``), the paper's rest-to-rest plan
    made on ``model``, from the plan's start and from the paper's off-path start."""
    plan = REST_TO_REST.plan(model)
    for start_name, start in (("plan's start", plan.start), ("off-path start", TRACKING_START)):
        q0, qd0 = initial_joints(plan, start)
        stepped = make_controller(plan, controller, 1e-3)
        if compensate:
            stepped = with_friction_compensation(stepped, model.joint_friction)
        the_plant = make_plant(NOMINAL, "mujoco", errors, seed=0, **SENSORS)  # the real arm
        result = simulate(stepped, q0, qd0, plan.duration, the_plant)
        first = result.events[0] if result.events else None
        print(
            f"| {label} | {start_name} | {result.error_at(plan.duration):.3g} | "
            f"{first.kind.value if first else '-'} at {first.time if first else 0:.3f} s |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--skip-tracking", action="store_true")
    args = parser.parse_args()
    arm = load_arm("rrr")
    found = identification_rows(arm, args.seeds)
    for result in found[:1]:
        print("\n".join(result.lines()))
    rows = [accuracy(arm, r) for r in found]
    print("| quantity | relative error (per seed) |\n|---|---|")
    for key in rows[0]:
        print(f"| {key} | {', '.join(f'{row[key]:+.2e}' for row in rows)} |")
    if args.skip_tracking:
        return
    identified = found[0].arm
    print("| model | start | CP error at T [m] | first event |\n|---|---|---|---|")
    tracking(arm, "nominal")
    tracking(identified, "identified")
    tracking(identified, "identified, actuated friction compensated", compensate=True)
    no_passive = PlantErrors(mass_scale=1.2, K_scale=0.9, friction=(2.0, 2.0, 0.0))
    tracking(arm, "nominal; plant without passive friction", errors=no_passive)
    tracking(
        identified,
        "identified, compensated; plant without passive friction",
        compensate=True,
        errors=no_passive,
    )
    tracking(arm, "robust on the nominal", controller="robust")
    tracking(identified, "robust on the identified, compensated", "robust", compensate=True)


if __name__ == "__main__":
    main()
