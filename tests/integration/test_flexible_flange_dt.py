"""Flange contact on the flexible track: the implicit rail side converges with the step size.

Case: the detailed LRV (seed 003, lrv_magalhaes2016) entering the R 150 m curve of
mountain_3km at 50 km/h on the CRTS II slab (s = 1493-1503 m: the leading outer wheels
w1r, w3r run on the gauge corner / flange root, the contact point jumping between them).
Reference: the same run at a quarter (long test) or half (default suite) of the step. The
outputs compared are those EN 14363 works with: the 200 Hz window-mean lateral force Y and wheel
load Q of the flanging wheels (mean, standard deviation, maximum).

Measured (session 3, ``python benchmarks/bench_run.py`` stretch, 200 Hz window means): Y max
15.96 / 15.97 / 16.17 kN (w1r) and 16.32 / 16.44 / 16.80 kN (w3r) at dt = 1e-4 / 5e-5 / 2.5e-5
s; the explicit rail side at 1e-4 s stopped on a 1.1 mm penetration after 0.75 s and with one
Newton iteration less (RailSide.IMPLICIT, rail_iterations 1) Y max was 23 kN (+43 %; +19 %
after the 20 Hz filter). The signals compared are low-pass filtered at 20 Hz (the band EN 14363
assesses forces in; the 200 Hz samples carry the contact-point jumps between gauge corner and
flange root, which converge slowly). Filtered, 1e-4 vs 2.5e-5 s: means +0.1 %, maxima -1.9 /
-2.8 %, standard deviations -7 / -9 % (5e-5 s: -5 / -8 %, the least converged quantity).
Since session 4 (foot point with the 3-D tangent, contact damping without the spin, rail
velocity in it; docs/validation.md §6) the stretch converges much better: 200 Hz window means,
1e-4 vs 2.5e-5 s, Y mean equal, standard deviation -1 %, maximum -0.1 / -0.2 %
(docs/track_structures.md). Tolerances (kept): mean 1 %, maximum 4 %; standard deviation 20 % over the 10 m of the long test only
(the default test's 4 m leave 0.19 s of filtered signal, too short for a spread: the detailed
LRV's clearance joints make the trajectory sensitive to any change of the Newton path,
docs/performance.md, so single samples and short-window spreads differ between runs that agree
in mean and maximum).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vtihomolog.assess.filters import FilterSpec, FilterType, apply_filter
from vtihomolog.simulate import run_case
from vtihomolog.track.flexible.coupling import ContactTime, CouplingOptions, RailSide
from vtihomolog.track.track_loader import load_track

FLANGING = ("w1r", "w3r")


def _run(dt, distance, **coupling):
    tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    opts = CouplingOptions(contact_time=ContactTime.END, **coupling)
    return run_case("lrv_magalhaes2016", tr, 50 / 3.6, "detailed", None, dt=dt, start=1500.0,
                    distance=distance, settle_time=0.5, track_coupling=opts)


LP20 = FilterSpec(FilterType.LOWPASS, f_high=20.0, order=4)
EDGE = 0.05          # zero-phase filter end transients left out [s]


def _stats(res):
    df = res.to_pandas()
    fs = 1.0 / float(np.median(np.diff(df.index.to_numpy())))
    n = int(round(EDGE * fs))
    out = {}
    for w in FLANGING:
        for q in ("Y", "Q"):
            x = apply_filter(df[f"{w}.{q} [N]"].to_numpy(), fs, LP20)[n:-n]
            out[(w, q)] = (x.mean(), x.std(), x.max())
    return out


def _compare(a, b, mean_tol=0.01, max_tol=0.04, std_tol=None):
    for key in a:
        (ma, sa, xa), (mb, sb, xb) = a[key], b[key]
        assert abs(ma - mb) <= mean_tol * abs(mb), (key, "mean", ma, mb)
        assert abs(xa - xb) <= max_tol * abs(xb), (key, "max", xa, xb)
        if key[1] == "Y" and std_tol is not None:
            assert abs(sa - sb) <= std_tol * sb, (key, "std", sa, sb)


def test_flange_forces_at_1e4_match_half_the_step():
    coarse, fine = _run(1e-4, 4.0), _run(5e-5, 4.0)
    assert coarse.success and fine.success
    a, b = _stats(coarse), _stats(fine)
    assert max(v[2] for k, v in a.items() if k[1] == "Y") > 12e3   # flange contact happened
    _compare(a, b)


@pytest.mark.long
def test_flange_forces_at_1e4_match_a_quarter_of_the_step_and_explicit_fails():
    coarse, fine = _run(1e-4, 10.0), _run(2.5e-5, 10.0)
    assert coarse.success and fine.success
    _compare(_stats(coarse), _stats(fine), std_tol=0.20)
    # the physics of the correction: without it the same run stops on a penetration
    explicit = _run(1e-4, 10.0, rail_side=RailSide.EXPLICIT)
    assert not explicit.success and "penetration" in explicit.message
    # one track solve per engine step (no Newton iteration) misses the maxima by more than the
    # 4 %: before the session-4 contact fixes by +19 % (w1r, filtered 17.06 vs 14.37 kN), after
    # them by less (w1r -1.8 %, w3r +4.7 %: 15.96 vs 15.25 kN), so DEFAULT_RAIL_ITERATIONS stays 2
    single = _stats(_run(1e-4, 10.0, rail_iterations=1))
    ref = _stats(fine)
    worst = max(abs(single[k][2] - ref[k][2]) / abs(ref[k][2]) for k in ref if k[1] == "Y")
    assert worst > 0.04
