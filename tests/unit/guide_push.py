"""Test load shared by the clearance-joint and Newton tests: the detailed LRV's axleboxes
pushed into their guides (the scenario of the coupling study, benchmarks/bench_vehicle.py)."""
from __future__ import annotations

import numpy as np


class AxleboxGuidePush:
    """Lateral force on every axlebox into its guides, F_y = 4 kN (1 + 0.75 sin 2 pi 10 t)
    after a 20 ms ramp; a force provider of the engine."""

    def __init__(self, model):
        names = model.body_names
        self.bodies = np.array([k for k, n in enumerate(names) if n.startswith("axlebox")])
        self.F = np.zeros((len(names), 3))
        self.F[self.bodies, 1] = 4.0e3

    def compute(self, t, state):
        a = min(1.0, t / 0.02) * (1.0 + 0.75 * np.sin(2 * np.pi * 10.0 * t))
        return self.F * a, np.zeros_like(self.F)
