"""Test load shared by the clearance-joint and Newton tests: the detailed LRV's axleboxes
pushed into their guides (the scenario of the coupling study, benchmarks/bench_vehicle.py)."""
from __future__ import annotations

import numpy as np


class AxleboxGuidePush:
    """Lateral force on every axlebox into its guides, F_y = 4 kN (1 + oscillation sin 2 pi
    10 t) after a linear ramp of ``ramp`` [s] (default 20 ms, oscillation 0.75); a force
    provider of the engine."""

    def __init__(self, model, ramp: float = 0.02, oscillation: float = 0.75):
        names = model.body_names
        self.bodies = np.array([k for k, n in enumerate(names) if n.startswith("axlebox")])
        self.F = np.zeros((len(names), 3))
        self.F[self.bodies, 1] = 4.0e3
        self.ramp, self.oscillation = float(ramp), float(oscillation)

    def compute(self, t, state):
        a = min(1.0, t / self.ramp) * (1.0 + self.oscillation * np.sin(2 * np.pi * 10.0 * t))
        return self.F * a, np.zeros_like(self.F)
