"""Hunting of the detailed light rail vehicle's wheelsets inside their guide clearances, against
Klingel's kinematic wavelength at the oscillation's amplitude.

Why this test exists: on tangent track the detailed LRV's carbody lateral accelerations are far
above the simple model's at 50 km/h (``reports/magalhaes2016``: y*rms 136 % against 105 % on
the slab line, 260 % in the demo). The detailed variant holds each axlebox in its bogie frame by
two guide pins with 1 mm radial clearance (Magalhaes, Ambrosio & Pombo 2016, Proc IMechE Part K
230(3), Tables 4-5: bearing radius 26 mm, journal radius 25 mm), the simple variant by stiff
linear guides (Table 3, 60000 kN/m). Inside the clearance a wheelset is restrained only by the
soft primary springs (Table 2), so it runs nearly as a free wheelset, which oscillates
kinematically at any speed; the guide impacts bound the amplitude: a limit cycle.

Reference (independent of the vehicle model): the kinematic oscillation of a wheelset without
inertia on straight track has the wavelength lambda = 2 pi sqrt(e0 r0 / gamma_e(y_hat))
(Klingel 1883; Wickens A.H. (2003) Fundamentals of Rail Vehicle Dynamics, ch. 2), with the
equivalent conicity gamma_e of the nonlinear rolling-radius difference at the oscillation's
amplitude y_hat per EN 15302 Annex B (integration of the kinematic motion;
``vtihomolog.contact.conicity.equivalent_conicity``, validated against closed forms in
``test_conicity_en15302.py``). S1002 on 60E1 1:40, gauge 1435 mm, flange back 1360 mm,
r0 = 0.375 m (the LRV's wheel centres, Table 1), e0 = 0.75 m (half the nominal distance of the
contact points).

Tolerances: the wavelength within 5 % of Klingel's (the wheelsets have mass, creep compliance
and the primary springs' small yaw stiffness; measured +1.4 to +2.7 % at 50 km/h); the
oscillation is sustained (amplitude in the last 4 s >= 0.5 mm after a 2 mm initial offset;
measured 0.91-1.08 mm). The simple variant, same start, decays to below 5 % of its initial
amplitude (measured 4.4e-4 -> 3e-6 m).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from oscillation import cycle_amplitudes, up_crossings
from vtihomolog.contact.conicity import contact_functions, equivalent_conicity, setup_wheelset_track
from vtihomolog.profiles import rail_60e1, s1002
from vtihomolog.simulate import run_case

R0 = 0.375      # nominal rolling radius of the LRV [m] (seed 003 Table 1, wheel centre height)
E0 = 0.75       # half the nominal lateral distance of the contact points [m]
SPEED = 50 / 3.6
DURATION = 8.0  # simulated [s]; the last 4 s are evaluated


def klingel_wavelength(amplitude: float) -> float:
    """Kinematic wavelength [m] of an S1002 wheelset on 60E1 1:40 at the amplitude [m]."""
    wt = setup_wheelset_track(s1002(), rail_60e1(), gauge=1.435, inclination=math.atan(1 / 40),
                              back_to_back=1.360, r0=R0)
    y = np.linspace(-0.008, 0.008, 801)
    cf = contact_functions(wt, y)
    gamma = equivalent_conicity(y, cf.delta_r, [amplitude], r0=R0, e0=E0)[0]
    return 2 * math.pi * math.sqrt(E0 * R0 / gamma)


def _oscillation(d, wheelset: int, window: float):
    """Mean full-cycle amplitude [m] and mean wavelength [m] (up-crossings of the lateral
    displacement against the travelled distance) over the last ``window`` seconds."""
    t = d.index.to_numpy()
    last = t > t[-1] - window
    y = d[f"ws{wheelset}.y [m]"].to_numpy()[last]
    y = y - y.mean()
    s = d["s [m]"].to_numpy()[last]
    up, s_up = up_crossings(s, y)
    if len(up) < 3:
        return 0.0, math.nan
    return float(cycle_amplitudes(y, up).mean()), float(np.diff(s_up).mean())


def test_klingel_reference_is_in_the_expected_range():
    """The reference itself: ~5.6 m at 1 mm (gamma_e ~0.35), longer at larger amplitude."""
    assert 5.0 < klingel_wavelength(1e-3) < 6.5
    assert klingel_wavelength(3e-3) > klingel_wavelength(1e-3)


def test_detailed_lrv_wheelsets_hunt_inside_the_guide_clearance_at_klingel_wavelength():
    """Detailed LRV, 50 km/h, rigid perfect tangent, all wheelsets released 2 mm off centre
    (Δt = 2e-4 s): every wheelset keeps oscillating (>= 0.5 mm in the last 4 s) with the
    kinematic wavelength of its amplitude within 5 %."""
    res = run_case("lrv_magalhaes2016", "tangent_500m", SPEED, "detailed", None,
                   duration=DURATION, settle_time=0.5, dt=2e-4, initial_lateral_offset=0.002)
    assert res.success, res.message
    d = res.to_pandas()
    for w in (1, 2, 3, 4):
        amp, wavelength = _oscillation(d, w, 4.0)
        assert amp >= 0.5e-3, f"ws{w}: amplitude {amp * 1e3:.3f} mm, the oscillation died out"
        assert wavelength == pytest.approx(klingel_wavelength(amp), rel=0.05), f"ws{w}"


def test_simple_lrv_wheelsets_do_not_hunt():
    """Same start with the simple variant (stiff guides): the oscillation decays below 5 % of
    its amplitude in the first second."""
    res = run_case("lrv_magalhaes2016", "tangent_500m", SPEED, "simple", None,
                   duration=DURATION, settle_time=0.5, dt=2e-4, initial_lateral_offset=0.002)
    assert res.success, res.message
    d = res.to_pandas()
    t = d.index.to_numpy()
    for w in (1, 2, 3, 4):
        y = d[f"ws{w}.y [m]"].to_numpy()
        first = np.ptp(y[t < t[0] + 1.0]) / 2
        last = np.ptp(y[t > t[-1] - 4.0]) / 2
        assert first > 1e-4 and last < 0.05 * first, f"ws{w}: {first:.2e} -> {last:.2e} m"
