"""How hard a Bullet position motor presses against a stop: one revolute link driven towards a target
beyond an immovable box, its applied motor torque after 1 s against a model of Bullet's solver.

pybullet's POSITION_CONTROL motor is one row of its iterative (PGS) constraint solver: a velocity target
``min(max_velocity, position_gain * error / dt)`` whose impulse is bounded by the motor's force cap.
Against a stop the contact takes the joint's velocity back to zero in every iteration, and each iteration
the motor adds at most the impulse that brings the link to its velocity target again, so the torque
reached after the solver's ``N`` iterations is about::

    min(cap, N * I * min(max_velocity, position_gain * error / dt) / dt)

with ``I`` the link's inertia about its joint: far below the cap for light links (a finger). This is why
the reference's Pepper fingers squeeze the mug with a small part of their 0.144 N m (docs/fidelity.md,
Pepper's finger motors). Runs on pybullet alone:

    python benchmarks/bullet_motor_stall.py [-o stall.json]
"""
import argparse
import itertools
import json
import sys

import numpy as np

#: the motor's target and the angle at which the box stops the link (rad)
TARGET, STOP = 0.5, 0.1


def stall(p, mass, max_velocity, cap, iterations, length=0.03, position_gain=0.1, dt=1 / 240, seconds=1.0):
    """(applied torque after ``seconds``, joint angle, the model's torque) for one link against the box."""
    p.resetSimulation()
    p.setGravity(0, 0, 0)  # the motor alone against the stop
    p.setTimeStep(dt)
    p.setPhysicsEngineParameter(numSolverIterations=iterations)
    half = (length / 2, 0.005, 0.005)
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=(length / 2, 0, 0))
    link = p.createMultiBody(baseMass=0, basePosition=(0, 0, 1), linkMasses=[mass], linkCollisionShapeIndices=[shape],
                             linkVisualShapeIndices=[-1], linkPositions=[(0, 0, 0)], linkOrientations=[(0, 0, 0, 1)],
                             linkInertialFramePositions=[(length / 2, 0, 0)], linkInertialFrameOrientations=[(0, 0, 0, 1)],
                             linkParentIndices=[0], linkJointTypes=[p.JOINT_REVOLUTE], linkJointAxis=[(0, 1, 0)])
    # the box under the link's tip once it has turned by STOP (a turn about +y takes the tip down)
    box = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.01, 0.02, 0.01))
    tip = 0.9 * length
    p.createMultiBody(baseMass=0, baseCollisionShapeIndex=box,
                      basePosition=(tip, 0, 1 - tip * np.tan(STOP) - half[2] / np.cos(STOP) - 0.01))
    p.setJointMotorControl2(link, 0, p.VELOCITY_CONTROL, force=0)
    for _ in range(int(round(seconds / dt))):
        p.setJointMotorControl2(link, 0, p.POSITION_CONTROL, targetPosition=TARGET, maxVelocity=max_velocity,
                                force=cap, positionGain=position_gain)
        p.stepSimulation()
    q, _, _, torque = p.getJointState(link, 0)
    inertia = p.getDynamicsInfo(link, 0)[2][1] + mass * (length / 2) ** 2  # about the joint's axis
    model = min(cap, iterations * inertia * min(max_velocity, position_gain * (TARGET - q) / dt) / dt)
    return torque, q, model


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=0.144, help="the motor's force cap, N m (Pepper's fingers)")
    ap.add_argument("-o", "--output", help="write the rows as JSON")
    a = ap.parse_args(argv)
    try:
        import pybullet as p
    except ImportError:
        print("bullet_motor_stall: needs pybullet (pip install pybullet)", file=sys.stderr)
        return 2
    p.connect(p.DIRECT)
    rows = []
    print("| link mass (g) | max velocity (rad/s) | solver iterations | stop angle (rad) | torque (N m) | model (N m) |")
    print("|---|---|---|---|---|---|")
    for mass, vmax, n in itertools.product((0.005, 0.05), (0.5, 2.0, 12.56), (10, 50)):
        torque, q, model = stall(p, mass, vmax, a.cap, n)
        rows.append(dict(mass_kg=mass, max_velocity=vmax, iterations=n, angle=q, torque=torque, model=model))
        print(f"| {1000 * mass:g} | {vmax:g} | {n} | {q:.3f} | {torque:.4f} | {model:.4f} |")
    if a.output:
        with open(a.output, "w") as fh:
            json.dump(dict(cap=a.cap, target=TARGET, rows=rows), fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
