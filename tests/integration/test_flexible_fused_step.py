"""The implicit rail side in one compiled call gives bitwise the results of the Python chain.

``coupling.FUSED_IMPLICIT_STEP`` (default True) runs the three contact evaluations, the contact
stiffness, the local track solves and the loaded update of a coupled step in one numba call
(:func:`vtihomolog.track.flexible._coupled_kernel.implicit_rail_side`); False runs the same
kernels as separate Python calls (``FlexibleTrackContact._implicit_track_step``, the path all
validation of the implicit rail side was done with). Reference: that path; tolerance: none
(identical signals, pad-force tables and step counts). Case: the entry of the R 150 m curve of
mountain_3km on CRTS II at 50 km/h (flange contact on the leading outer wheels, the contact
point jumping between gauge corner and flange root), simple and detailed LRV (seed 003; the
detailed one has retried engine steps, so the rollback of the track is exercised too).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import vtihomolog.track.flexible.coupling as coupling
from vtihomolog.simulate import run_case
from vtihomolog.track.track_loader import load_track


def _run(variant, fused, monkeypatch, track_coupling=None):
    monkeypatch.setattr(coupling, "FUSED_IMPLICIT_STEP", fused)
    calls = []
    original = coupling.FlexibleTrackContact._fused_implicit_step

    def counting(self, *args):
        calls.append(1)
        return original(self, *args)

    monkeypatch.setattr(coupling.FlexibleTrackContact, "_fused_implicit_step", counting)
    tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    res = run_case("lrv_magalhaes2016", tr, 50 / 3.6, variant, None, start=1500.0, distance=2.5,
                   settle_time=0.2, track_coupling=track_coupling)
    return res, len(calls)


#: the settling iterations of the rail side (an option): 2 to 4 solves until 1e-7 m
SETTLING = coupling.CouplingOptions(contact_time=coupling.ContactTime.END,
                                    rail_iterations_max=4, rail_tolerance=1e-7)


@pytest.mark.parametrize("variant, settling", [("simple", False), ("detailed", False),
                                               ("detailed", True)])
def test_fused_step_equals_the_python_chain(variant, settling, monkeypatch):
    options = SETTLING if settling else None
    fused, n_fused = _run(variant, True, monkeypatch, options)
    chain, n_chain = _run(variant, False, monkeypatch, options)
    assert fused.success and chain.success
    assert n_fused > 2000 and n_chain == 0          # each path ran the one it names
    a, b = fused.to_pandas(), chain.to_pandas()
    assert a.shape == b.shape and a.shape[0] > 30
    assert np.array_equal(a.to_numpy(), b.to_numpy(), equal_nan=True)
    for key in ("steps", "newton_iterations", "retried_steps", "accepted_steps"):
        assert fused.solver.get(key) == chain.solver.get(key), key
    ta = fused.metadata["flexible_track_passage"]
    tb = chain.metadata["flexible_track_passage"]
    assert ta == tb
    # the same number of rail-side solves; with the settling option more than the least two in
    # some steps: its test ran and decided alike in both paths
    sa = fused.metadata["flexible_track"]["rail_solves_per_step"]
    assert sa == chain.metadata["flexible_track"]["rail_solves_per_step"]
    if settling:
        assert 2.0 < sa <= 4.0
    else:
        assert sa == pytest.approx(2.0, abs=0.05)       # two per step (retried attempts too)
    # the track's Newmark rule of the coupled runs, recorded (beta = gamma / 2), and the
    # one-step separations counted alike
    meta = fused.metadata["flexible_track"]
    assert meta["contact_separations"] == chain.metadata["flexible_track"]["contact_separations"]
    assert (meta["newmark_gamma"], meta["newmark_beta"]) == (coupling.DEFAULT_NEWMARK_GAMMA,
                                                             coupling.DEFAULT_NEWMARK_GAMMA / 2)
    # the flange stretch: flange contact happened (what makes the comparison worth something)
    assert a["w1r.Y [N]"].max() > 8e3
    if variant == "detailed":                       # retried steps: the track rolled back
        assert fused.metadata["flexible_track"]["retried_steps"] > 0
