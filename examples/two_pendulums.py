"""A system of two Chapter 4 pendulum loops in one run (README "Systems"): two pendulums with
different parameters, each with its own sliding-mode controller (the fixed-gain law 4.13 of
examples/pendulum_fuzzy_gain.py), one reference source for both, a step disturbance torque
added to the second pendulum's input through an actuation channel, and seeded sensor noise
on the first pendulum's angle through a measurement channel.

Each loop has its own surface and control output, so the metrics carry their labels:
``reaching_time_s1``, ``reaching_time_s2``, ``chattering_u1``, ``iae_theta2``, ...
The controller of the second loop is told the second pendulum's mass (``ctrl2.m_hat``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from smfc_fmi.describe.experiment import Experiment, Plant
from smfc_fmi.describe.system import Channel, Noise, Source, System

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pendulum_fuzzy_gain import REFERENCES, T, controller  # noqa: E402 - the sibling example

STOP = 2.0

#: a 0.5 N.m torque on the second pendulum from t = 1 s on
def disturbance(t: float) -> float:
    return 0.5 if t >= 1.0 - 1e-9 else 0.0


SYSTEM = System(
    name="two_pendulums",
    description="two pendulum loops, a disturbance on the second, sensor noise on the first",
    components={
        "ctrl1": controller("conventional"),
        "ctrl2": controller("conventional"),
        "pend1": Plant("pendulum", {"m": 1.0, "l": 1.0, "theta0": 0.0, "dtheta0": 0.2}),
        "pend2": Plant("pendulum", {"m": 1.5, "l": 1.0, "theta0": 0.1, "dtheta0": 0.0}),
        "ref": Source(REFERENCES, "theta_d = 0.15 + 0.35 sin t and its derivatives"),
        "sensor1": Channel(Noise(sigma=1e-3, seed=7, period=T), description="angle sensor noise"),
        "torque2": Channel(disturbance, description="step disturbance torque"),
    },
    connections=[
        ("pend1.theta", "sensor1.in"), ("sensor1.out", "ctrl1.theta"),
        ("pend1.dtheta", "ctrl1.dtheta"),
        ("pend2.theta", "ctrl2.theta"), ("pend2.dtheta", "ctrl2.dtheta"),
        *((f"ref.{r}", f"ctrl{i}.{r}") for i in (1, 2) for r in REFERENCES),
        ("ctrl1.u", "pend1.u"),
        ("ctrl2.u", "torque2.in"), ("torque2.out", "pend2.u"),
    ],
    parameters={"ctrl2.m_hat": 1.5, "pend2.g": 9.81},
    stop_time=STOP,
    track={"theta1": ("pend1.theta", "ref.theta_d"), "theta2": ("pend2.theta", "ref.theta_d")},
    surfaces={"s1": "ctrl1.s", "s2": "ctrl2.s"},
    boundary=0.4,
    control={"u1": "ctrl1.u", "u2": "ctrl2.u"},
)

EXPERIMENT = Experiment(name="two_pendulums", runs=[SYSTEM], description=SYSTEM.description)
