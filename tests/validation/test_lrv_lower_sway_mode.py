"""Lower-sway (carbody roll) mode of the seed-003 light rail vehicle, simple variant, against a
closed-form three-degree-of-freedom eigen-analysis of its secondary suspension.

Why this test exists: on the 3.2 km slab line the simple LRV loses contact over metres, with
all four wheels of one side unloading together at ~0.85 Hz (``reports/magalhaes2016``). The
seed's secondary suspension (Magalhaes, Ambrosio & Pombo 2016, Proc IMechE Part K 230(3),
Tables 3 and 6) damps the carbody's roll only through the roller-skates (c = 100 N s/m each)
and the kingpins' linear elements (c = 30 N s/m): the mode is practically undamped. Here the
whole running model (vehicle in Exudyn, wheel-rail contact, rigid perfect tangent) is given a
roll-moment pulse and its free oscillation is compared with the hand analysis.

Reference (closed form, independent of the code): carbody lateral y_c and roll phi_c and the
bogie frames' roll phi_b (both bogies alike, laterally held by their guides and wheelsets),
with the kingpins' lateral springs (Table 3, 2000 kN/m, at zeta = -1.015 m on the carbody),
the skates' vertical springs (Table 6, 900 kN/m at eta = +-0.650 m, zeta = -0.920 m, carrying
the carbody's weight: overturning stiffness -m g (z_c - z_skate)), the primary vertical
springs (Table 2, 350 kN/m, 4 per side per bogie at +-0.735 m), masses and roll inertias of
Table 1. Undamped free vibration of the linear system M q'' + C q' + K q = 0 (Meirovitch L.
(1986) Elements of Vibration Analysis, 2nd ed., McGraw-Hill, ch. 4; the lower-sway mode of a
railway vehicle: Iwnicki S. (ed.) (2006) Handbook of Railway Vehicle Dynamics, CRC, ch. 9).

Tolerances: frequency 5 % (the hand model neglects the wheelsets' lateral freedom on the
rails and the bogies' lateral/yaw coupling); damping ratio within +-1 % of critical (hand
model 0.02 %; in running the wheel-rail creep forces add or take a fraction of a percent).
"""
from __future__ import annotations

import numpy as np
import pytest

from oscillation import cycle_amplitudes, up_crossings
from vtihomolog.definitions import load_vehicle
from vtihomolog.simulate import run_case

G = 9.81
# Magalhaes et al. (2016) Table 1 (carbody and bogie frame), Tables 2, 3, 6 (springs, dampers)
M_C, I_XC, Z_C = 11400.0, 18791.0, 1.655       # carbody mass [kg], roll inertia [kg m^2], CoG [m]
I_XB, Z_B = 648.0, 0.640                       # bogie frame roll inertia [kg m^2], CoG [m]
K_SKATE, C_SKATE, Y_SKATE, Z_SKATE = 900e3, 100.0, 0.650, Z_C - 0.920   # [N/m], [N s/m], [m], [m]
K_KINGPIN, C_KINGPIN, Z_KINGPIN = 2000e3, 30.0, Z_C - 1.015              # [N/m], [N s/m], [m]
K_PRIMARY, Y_PRIMARY = 350e3, 0.735            # primary vertical spring [N/m], lateral arm [m]


def lower_sway_hand_analysis():
    """Frequency [Hz] and damping ratio [-] of the lowest lateral/roll mode (see module doc)."""
    kingpin = np.array([1.0, -(Z_KINGPIN - Z_C), Z_KINGPIN - Z_B])   # relative lateral motion
    skate = np.array([0.0, 1.0, -1.0])                                # relative roll
    stiffness = 2 * K_KINGPIN * np.outer(kingpin, kingpin) \
        + 4 * K_SKATE * Y_SKATE ** 2 * np.outer(skate, skate)
    damping = 2 * C_KINGPIN * np.outer(kingpin, kingpin) \
        + 4 * C_SKATE * Y_SKATE ** 2 * np.outer(skate, skate)
    stiffness[2, 2] += 2 * 8 * K_PRIMARY * Y_PRIMARY ** 2             # two bogies, 8 springs
    stiffness[1, 1] -= M_C * G * (Z_C - Z_SKATE)                      # weight on the skates
    mass = np.diag([M_C, I_XC, 2 * I_XB])
    a = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)]])
    ev = np.linalg.eigvals(a)
    lowest = min((e for e in ev if e.imag > 0), key=lambda e: e.imag)
    return lowest.imag / (2 * np.pi), -lowest.real / abs(lowest)


class RollMomentPulse:
    """Force provider: roll moment about the global x axis on one body, t_on <= t < t_off [N m]."""

    def __init__(self, body: int, moment: float, t_on: float, t_off: float):
        self.bodies = np.array([body])
        self.moment, self.t_on, self.t_off = moment, t_on, t_off

    def compute(self, t, state):
        force = np.zeros((state.position.shape[0], 3))
        torque = np.zeros_like(force)
        if self.t_on <= t < self.t_off:
            torque[0, 0] = self.moment
        return force, torque


def test_hand_analysis_is_the_lightly_damped_lower_sway():
    """The reference itself: ~0.85 Hz with 0.02 % of critical damping."""
    f, zeta = lower_sway_hand_analysis()
    assert 0.8 < f < 0.9 and zeta < 1e-3


def test_simple_lrv_lower_sway_free_oscillation_vs_hand_analysis():
    """Free roll oscillation after a 30 kN m x 0.3 s roll-moment pulse on the carbody, simple
    LRV at 40 km/h on rigid perfect tangent (Δt = 2e-4 s): the side-to-side wheel-load transfer
    (sum Q_left - sum Q_right) / sum Q oscillates at the hand analysis' frequency within 5 %
    and its amplitude neither decays nor grows by more than 1 % of critical damping."""
    vehicle = load_vehicle("lrv_magalhaes2016", "simple")
    carbody = [b.name for b in vehicle.bodies].index("carbody")
    res = run_case(vehicle, "tangent_500m", 40 / 3.6, duration=7.0, settle_time=0.5, dt=2e-4,
                   extra_providers=[RollMomentPulse(carbody, 30e3, 0.6, 0.9)])
    assert res.success, res.message
    d = res.to_pandas()
    left = sum(d[f"w{i}l.Q [N]"] for i in (1, 2, 3, 4))
    right = sum(d[f"w{i}r.Q [N]"] for i in (1, 2, 3, 4))
    t = d.index.to_numpy()
    transfer = ((left - right) / (left + right)).to_numpy()
    free = t > 1.2
    t, x = t[free], transfer[free] - transfer[free].mean()
    # without the skates' and kingpins' restoring forces there would be no oscillation at all
    assert np.abs(x).max() > 0.1

    up, t_up = up_crossings(t, x)
    assert len(t_up) >= 4
    f_sim = 1.0 / np.diff(t_up).mean()
    # amplitude of each full cycle between up-crossings -> logarithmic decrement
    amp = cycle_amplitudes(x, up)
    delta = np.log(amp[0] / amp[-1]) / (len(amp) - 1)
    zeta_sim = delta / np.hypot(2 * np.pi, delta)

    f_hand, zeta_hand = lower_sway_hand_analysis()
    assert f_sim == pytest.approx(f_hand, rel=0.05)
    assert abs(zeta_sim - zeta_hand) < 0.01
