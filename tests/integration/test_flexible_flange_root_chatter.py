"""The flange-root chatter of the detailed LRV on slab track and its remedy (long run).

Case: the start of the seed-003 study's 40 km/h run (detailed LRV, ``mountain_3km`` on
``crts_ii`` from s = 12.46 m, 290 m: 185 m of tangent and the first 100 m of the R 300 m curve),
Δt = 2e-4 s. With the average-acceleration rule for the track step (Newmark γ = 1/2) the rail's
roll under the leading outer wheels oscillates self-excited at the flange root and the contact
is lost for single steps (67–164 times here; 7631 at 1e-4 s: the count grows as the step
shrinks, so it is not a converged result). With the coupled runs' default, γ = 0.55,
β = 0.275 (numerical damping, ``DEFAULT_NEWMARK_GAMMA``), there is none at 2e-4, 1e-4 or
5e-5 s (docs/performance.md "Session 8"). Reference: that self-convergence; tolerance: no
separation at all with the default, and the baseline run shows the chatter (> 20 separations)
so that the test is not vacuous. About 5 minutes; behind the ``long`` marker.
"""
from __future__ import annotations

import dataclasses

import pytest

from vtihomolog.simulate import run_case
from vtihomolog.track.flexible import coupling
from vtihomolog.track.track_loader import load_track

#: the study's start (vehicle reference one wheelbase plus 1 m from the track start) [m]
STUDY_START = 12.455555555555556


def _run(gamma):
    """The 290 m with the track step's Newmark gamma (None: the default); returns the run's
    one-step separations (``flexible_track.contact_separations`` of the metadata) and result."""
    tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    options = coupling.CouplingOptions(contact_time=coupling.ContactTime.END, newmark_gamma=gamma)
    res = run_case("lrv_magalhaes2016", tr, 40 / 3.6, "detailed", None, dt=2e-4,
                   start=STUDY_START, distance=290.0, settle_time=0.5, track_coupling=options)
    return res.metadata["flexible_track"]["contact_separations"], res


@pytest.mark.long
def test_damped_track_step_removes_the_flange_root_chatter():
    n_damped, damped = _run(None)                                # the default rule
    assert damped.success
    assert damped.metadata["flexible_track"]["newmark_gamma"] == coupling.DEFAULT_NEWMARK_GAMMA
    assert n_damped == 0
    sig = damped.to_pandas()
    contact = sig[[c for c in sig.columns if c.endswith(".contact [-]")]].to_numpy()
    assert contact.shape[1] == 8 and (contact == 0).sum() == 0
    # the curve was reached and the leading outer wheel was pressed against its rail (Y up to
    # 8.7 kN measured; the chatter's flange-root contact carries 25-50 kN normal force)
    assert sig["s [m]"].max() > 290.0 and sig["w1r.Y [N]"].abs().max() > 5e3
    n_plain, plain = _run(0.5)
    assert plain.success and n_plain > 20
    # and the chatter is what cost the Newton work
    steps = lambda r: max(int(r.solver["steps"]), 1)
    assert (plain.solver["jacobian_updates"] / steps(plain)
            > 10 * damped.solver["jacobian_updates"] / steps(damped))
