"""Time-step convergence of a run on irregular track, and the accuracy of the run's Newton
tolerance.

Case: the seed-003 light rail vehicle (``lrv_magalhaes2016``, simple variant) on
``default_demo`` (German low-level irregularities 3-50 m, seed 1) from s = 30 m (after the
20 m fade-in, tangent track), 50 km/h, 0.2 s settling, 200 Hz outputs.

Quantities: the wheel loads Q low-passed at 20 Hz (EN 14363 quasi-static filter, 4th-order
Butterworth, zero phase, :mod:`vtihomolog.assess.filters`) and the carbody accelerations
(lateral and vertical, both measurement points) low-passed at 20 Hz; for each the RMS of the
dynamic part (mean removed) over all channels and the largest |dynamic part| (peak).

Convergence criterion (Richardson extrapolation, grid convergence index): with the relative
change ``e = |m_h - m_{h/2}| / |m_{h/2}|`` between two step sizes of ratio r = 2 and the order
p, the error of the finer solution is estimated by ``Fs e / (r^p - 1)`` (Roache P.J. (1994)
Perspective: a method for uniform reporting of grid refinement studies, J. Fluids Eng. 116,
405-413, Eqs. (1)-(3); Richardson L.F. (1911) Phil. Trans. R. Soc. A 210, 307-357). The
staggered contact coupling is first order (p = 1), so the GCI with Fs = 3 (two grids) is 3 e.
The study of docs/performance.md section 4 (dt = 1e-4 ... 1.25e-5 s, 1 s recorded) found
changes of 0.8-2.1 % per halving of dt for these aggregated metrics once the forces are
recorded as window means, scattering around 1-2 % rather than falling as 2^-p
(non-asymptotic), and 14 % (RMS) / 51 % (peak) for the instantaneous 200 Hz samples.
Tolerance: e <= 3.5 % between the two finest steps, i.e. an estimated error (GCI, p = 1,
Fs = 3) of <= 10.5 %.

Newton tolerance: a run at the default :data:`vtihomolog.simulate.DEFAULT_NEWTON_TOLERANCE`
(10 N) against a reference at 1e-6 N absolute, 1e-10 relative, same dt: the 20 Hz-filtered Q
differ by at most 0.5 % of the static wheel load Q0 and by at most half of the change from
dt = 1e-4 to 5e-5 s (the Newton error must stay below the time-discretisation error) or, where
both are negligible, by at most 0.01 % of Q0 (2 N; EN 14363 forces are reported to 0.1 kN);
the filtered carbody accelerations by at most 1 % of their RMS. Session 3: Newton error 1.93 N
against a dt change of 2.74 N; before the per-wheelset placement on the rails the start
transient (one wheelset carrying the vehicle) made the dt change 13.7 N and the Newton error
4.08 N.
"""
import numpy as np
import pytest

from vtihomolog import simulate
from vtihomolog.assess.filters import FilterSpec, FilterType, apply_filter

VEHICLE, TRACK, SPEED, START, SETTLE = "lrv_magalhaes2016", "default_demo", 50 / 3.6, 30.0, 0.2
LP20 = FilterSpec(FilterType.LOWPASS, f_high=20.0, order=4)
EDGE = 0.05            # filter end transients excluded from the metrics [s]
TOL_DT = 0.035          # relative change between the two finest steps (see module docstring)


def _run(dt, duration, **kw):
    res = simulate.run_case(VEHICLE, TRACK, SPEED, "simple", duration=duration,
                            settle_time=SETTLE, start=START, dt=dt, static_loads={},
                            checkpoint_interval=0.0, **kw)
    assert res.success, res.message
    return res


def _filtered(res):
    df = res.to_pandas()
    fs = simulate.RunSettings().output_rate
    qc = [c for c in df.columns if c.endswith(".Q [N]")]
    ac = [c for c in df.columns if c.startswith("carbody") and (".acc_y " in c or ".acc_z " in c)]
    assert len(qc) == 8 and len(ac) == 4
    q = np.column_stack([apply_filter(df[c].to_numpy(), fs, LP20) for c in qc])
    a = np.column_stack([apply_filter(df[c].to_numpy(), fs, LP20) for c in ac])
    # the zero-phase filter's end transients (odd-extension padding of the first and last
    # samples) are not part of the response: drop EDGE s at each end
    n = int(round(EDGE * fs))
    return q[n:-n], a[n:-n]


def _metrics(res):
    q, a = _filtered(res)
    dq, da = q - q.mean(axis=0), a - a.mean(axis=0)
    return {"Q rms": float(np.sqrt((dq ** 2).mean())), "Q peak": float(np.abs(dq).max()),
            "acc rms": float(np.sqrt((da ** 2).mean())), "acc peak": float(np.abs(da).max())}


def _rel_changes(coarse, fine):
    return {k: abs(coarse[k] - fine[k]) / abs(fine[k]) for k in fine}


@pytest.fixture(scope="module")
def runs():
    """Default settings at dt = 1e-4 and 5e-5 s, and a tight-Newton reference at 1e-4 s (0.5 s)."""
    return {"1e-4": _run(1e-4, 0.5), "5e-5": _run(5e-5, 0.5),
            "tight": _run(1e-4, 0.5, newton_tolerance=1e-6, newton_relative_tolerance=1e-10)}


def test_filtered_wheel_loads_and_carbody_accelerations_converge_in_dt(runs):
    """RMS and peak of the 20 Hz-filtered Q and carbody accelerations change by <= 3.5 %
    from dt = 1e-4 to 5e-5 s (GCI estimate <= 10.5 %, Roache 1994; module docstring)."""
    m1, m2 = _metrics(runs["1e-4"]), _metrics(runs["5e-5"])
    assert m2["Q rms"] > 100.0 and m2["acc rms"] > 0.05      # the irregularities excite the run
    e = _rel_changes(m1, m2)
    assert max(e.values()) <= TOL_DT, (e, m1, m2)


def test_default_newton_tolerance_is_accurate(runs):
    """Default Newton tolerance (10 N) against 1e-6 N / 1e-10: max |dQ_20Hz| <= 0.5 % Q0 and
    <= half the dt = 1e-4 -> 5e-5 s change; max |d acc_20Hz| <= 1 % of its RMS; and it needs
    fewer Newton iterations (the reason for the setting)."""
    q_ref, a_ref = _filtered(runs["tight"])
    q, a = _filtered(runs["1e-4"])
    q_fine, _ = _filtered(runs["5e-5"])
    q0 = float(np.mean(q_ref))
    dq_newton = float(np.abs(q - q_ref).max())
    dq_dt = float(np.abs(q - q_fine).max())
    assert dq_newton <= 5e-3 * q0, (dq_newton, q0)
    assert dq_newton <= max(0.5 * dq_dt, 1e-4 * q0), (dq_newton, dq_dt, q0)
    a_rms = float(np.sqrt(((a_ref - a_ref.mean(axis=0)) ** 2).mean()))
    assert float(np.abs(a - a_ref).max()) <= 0.01 * a_rms
    it = runs["1e-4"].solver["newton_iterations"] / runs["1e-4"].solver["steps"]
    it_ref = runs["tight"].solver["newton_iterations"] / runs["tight"].solver["steps"]
    assert it < 0.6 * it_ref, (it, it_ref)


@pytest.mark.long
def test_three_step_sizes_and_sampling_defect():
    """dt = 1e-4, 5e-5, 2.5e-5 s, 1 s recorded: the change between the two finest steps is
    <= 3.5 % (GCI <= 10.5 %, Roache 1994); with instantaneous 200 Hz samples
    (``output_averaging=False``) the same bound holds from 1e-4 to 5e-5 s.

    History: before the end-of-step contact predictor and the shared overlap at the S1002/60E1
    contact jump (session 2), Q carried 0.5-1.6 kN RMS at 100-300 Hz, which 200 Hz samples
    aliased below 20 Hz, and the sampled Q peak changed by more than 3 x 3.5 % per dt halving
    (docs/performance.md section 4; this test asserted that). Measured after the fixes: 0.43 %
    for the sampled Q peak, i.e. the aliased vibration is gone with them (the window mean stays
    the default: it is the right estimator of a force held over each step)."""
    m = [_metrics(_run(dt, 1.0)) for dt in (1e-4, 5e-5, 2.5e-5)]
    e = _rel_changes(m[1], m[2])
    assert max(e.values()) <= TOL_DT, (e, m)
    s = [_metrics(_run(dt, 1.0, output_averaging=False)) for dt in (1e-4, 5e-5)]
    e_s = _rel_changes(s[0], s[1])
    assert max(e_s.values()) <= TOL_DT, e_s
