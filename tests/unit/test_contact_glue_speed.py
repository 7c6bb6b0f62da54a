"""The faster per-step glue between the wheel-rail contact and the flexible track gives the same
results as the glue it replaced.

The rail state handed to the contact (:class:`~vtihomolog.contact.wheel_rail.PackedRailState`,
one block copy instead of a checked dataclass per step) and the per-wheel rail loads
(:meth:`WheelRailContact.rail_load_resultants`, one compiled call instead of ``rail_loads()``
and a dozen numpy operations) only move data and repeat the old arithmetic operation by
operation: sums of the two points of a wheel (``a + b``, as ``sum(axis=2)`` over two items),
the same products and quotients in the same order, no reassociation, no fused multiply-add
(numba without fastmath). The results must therefore be **bitwise equal** (tolerance 0), not
merely close: any difference means an operation changed. The reference is the previous
implementation, kept verbatim below (``_ref_rail_state``, ``_ref_wheel_loads``, from
``vtihomolog/track/flexible/coupling.py`` before this change) and run in the same process
on the same inputs. The physics of the load combination (resultant of parallel forces) is
checked against hand statics separately.
"""
from __future__ import annotations

import sys
import types

import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.contact.wheel_rail import (ContactSettings, Kernel, PackedRailState, RailState,
                                           RAIL_STATE_ROWS, WheelRailContact,
                                           rail_load_resultants)
from vtihomolog.errors import DefinitionError
from vtihomolog.track.flexible.coupling import ContactTime, CouplingOptions, RailSide

sys.path.insert(0, str(REPO_ROOT / "tests" / "integration"))
from test_flexible_coupling_harness import run, sine_irregularities  # noqa: E402

DURATION = 0.05     # s of coupled simulation per run (500 steps at dt = 1e-4 s)
DT = 1e-4


# ----------------------------------------------------------------------------- old glue
def _ref_rail_state(self):
    """FlexibleTrackContact._rail_state before the change (verbatim)."""
    tr = self.track
    smp = tr.sample_array(self._rail, self._x_next, out=self._smp)
    w, v, phi = smp[0], smp[1], smp[2]
    w_dot, v_dot, phi_dot = smp[5], smp[6], smp[7]
    if self.options.substeps > 1 and self._acc_n:
        tau = self._acc_n * self.dt
        w, v, phi = w + tau * w_dot, v + tau * v_dot, phi + tau * phi_dot
    W = self.n_wheelsets
    raw = self._raw
    np.multiply(phi_dot, -self.h, out=raw[0])
    raw[0] += v_dot
    raw[1] = w_dot
    raw[2] = phi_dot
    fc = self.options.rail_velocity_cutoff
    if fc == 0.0:
        vel = np.zeros_like(raw)
    elif not np.isfinite(fc):
        vel = raw.copy()
    else:
        if self._vel_filt is None:
            self._vel_filt = raw.copy()
        else:
            self._vel_filt += self._vel_gain * (raw - self._vel_filt)
        vel = self._vel_filt
    w, v, phi = w.copy(), v.copy(), phi.copy()
    out = RailState(lateral=(v - self.h * phi).reshape(W, 2), vertical=w.reshape(W, 2),
                    roll=phi.reshape(W, 2), lateral_velocity=vel[0].reshape(W, 2),
                    vertical_velocity=vel[1].reshape(W, 2), roll_velocity=vel[2].reshape(W, 2))
    self._rs_cache = (w, v, phi)
    return out


def _ref_wheel_loads(self):
    """FlexibleTrackContact._wheel_loads before the change (verbatim)."""
    rl = self.contact.rail_loads()
    f = rl["force_track [N]"]
    fz_pt = f[..., 2]
    fy = f[..., 1].sum(axis=2).ravel()
    fz = fz_pt.sum(axis=2).ravel()
    e_pt = np.array([1.0, -1.0])[None, :, None] * rl["rail_lateral [m]"]
    num = (e_pt * fz_pt).sum(axis=2).ravel()
    e = np.where(np.abs(fz) > 0.0, num / np.where(np.abs(fz) > 0.0, fz, 1.0), 0.0)
    if not self.track.model.lateral:
        fy = np.zeros_like(fy)
    return rl["s [m]"], fy, fz, e


def _install_old(prov, log):
    prov._rail_state = types.MethodType(_ref_rail_state, prov)
    prov._wheel_loads = types.MethodType(_ref_wheel_loads, prov)


def _install_shadow(prov, log):
    """Every step: evaluate the old glue on the provider's current state first (its filter
    state restored afterwards), then the new glue, and log whether they agree bitwise."""
    new_rs, new_wl = prov._rail_state, prov._wheel_loads

    def rail_state():
        vf = None if prov._vel_filt is None else prov._vel_filt.copy()
        old = _ref_rail_state(prov)
        cache = [a.copy() for a in prov._rs_cache]
        vf_old = None if prov._vel_filt is None else prov._vel_filt.copy()
        prov._vel_filt = vf
        new = new_rs()
        same = all(np.array_equal(getattr(new, f), getattr(old, f)) for f in RAIL_STATE_ROWS)
        same &= all(np.array_equal(x, y) for x, y in zip(prov._rs_cache, cache))
        same &= (vf_old is None) == (prov._vel_filt is None) and (
            vf_old is None or np.array_equal(vf_old, prov._vel_filt))
        log.append(("rail_state", bool(same), float(np.abs(new.packed).max(axis=(1, 2)).min())))
        return new

    def wheel_loads():
        old = _ref_wheel_loads(prov)
        new = new_wl()
        log.append(("wheel_loads", all(np.array_equal(x, y) for x, y in zip(new, old)),
                    float(np.abs(new[2]).max())))
        return new

    prov._rail_state = rail_state
    prov._wheel_loads = wheel_loads


def _run(mode: str, options, irregularities):
    """A harness run (``tests/integration/test_flexible_coupling_harness.py``) with the new glue
    (``mode`` "new"), the old glue ("old") or both compared every step ("shadow"), for the
    provider's whole life (static initialisation included). Returns the harness result and the
    shadow log."""
    import test_flexible_coupling_harness as harness
    from vtihomolog.definitions import load_vehicle

    vehicle = load_vehicle("lrv_magalhaes2016", "simple")
    orig = harness.flexible_contact_for
    log: list = []

    def factory(*a, **k):
        prov = orig(*a, **k)
        {"old": _install_old, "shadow": _install_shadow}[mode](prov, log)
        return prov

    harness.flexible_contact_for = orig if mode == "new" else factory
    try:
        return run(vehicle, "tangent_500m", 50 / 3.6, DURATION, DT, "crts_ii", s0=20.0,
                   irregularities=irregularities, options=options), log
    finally:
        harness.flexible_contact_for = orig


# run_case's coupling (state predicted to t_n+1), default rail-velocity filter (0 Hz: none),
# with the explicit rail side the old glue was written for (the implicit rail side calls the
# same two glue functions more often per step; its own tests: test_flexible_implicit.py)
END = CouplingOptions(contact_time=ContactTime.END, rail_side=RailSide.EXPLICIT)
# start-of-step coupling, track sub-cycled every 2nd step (rail state extrapolated between track
# steps, averaged loads), first-order filter of the rail velocities at 500 Hz
START_SUBSTEPS_FILTER = CouplingOptions(substeps=2, rail_velocity_cutoff=500.0)
# unfiltered rail velocities (creepages and normal damping see the raw Newmark velocities)
END_RAW_VELOCITY = CouplingOptions(contact_time=ContactTime.END, rail_velocity_cutoff=float("inf"))


def test_coupled_runs_are_bitwise_equal_old_vs_new():
    """0.05 s of the LRV (simple) at 50 km/h on the CRTS II slab track with 1 mm sine
    irregularities (``ContactTime.END``, as run_case), one run with the old glue and one with
    the new glue in the same process: wheel loads Q and lateral forces Y of every step, final
    body positions and velocities, the whole track state and the rail motion outputs are
    bitwise equal (tolerance 0; reason in the module docstring). The run is not trivial: Q is of
    the order of the static wheel load, Y is not zero and the rails deflect."""
    irr = sine_irregularities()
    (m0, p0, r0, s0), _ = _run("old", END, irr)
    (m1, p1, r1, s1), _ = _run("new", END, irr)
    assert s0.end_time == pytest.approx(DURATION) and s1.end_time == pytest.approx(DURATION)
    assert s1.newton_iterations == s0.newton_iterations
    t0, Q0, Y0 = r0.arrays()
    t1, Q1, Y1 = r1.arrays()
    assert Q0.shape == (round(DURATION / DT), 4, 2)
    np.testing.assert_array_equal(t1, t0)
    np.testing.assert_array_equal(Q1, Q0)
    np.testing.assert_array_equal(Y1, Y0)
    a, b = m0.state(), m1.state()
    for k in ("position", "velocity", "rotation", "angular_velocity"):
        np.testing.assert_array_equal(getattr(b, k), getattr(a, k), err_msg=k)
    np.testing.assert_array_equal(p1.track.stepper.x, p0.track.stepper.x)
    o0, o1 = p0.outputs(), p1.outputs()
    assert set(o0) == set(o1)
    for k in o0:
        np.testing.assert_array_equal(o1[k], o0[k], err_msg=k)
    # non-trivial: loaded wheels (LRV static wheel loads 20-30 kN), deflected rails, Y != 0
    assert np.all(np.abs(Q1).mean(axis=0) > 1.0e4)
    assert np.abs(Y1).max() > 10.0
    assert np.abs(o1["rail_vertical [m]"]).min() > 1.0e-5


@pytest.fixture(scope="module")
def shadow_raw_velocity():
    """A run with both glues compared every step (unfiltered rail velocities, so every row of
    the rail state is non-zero); also the provider of the per-call tests."""
    return _run("shadow", END_RAW_VELOCITY, sine_irregularities())


@pytest.mark.parametrize("variant", ["raw_velocity", "substeps_filter"])
def test_old_and_new_glue_agree_at_every_step(variant, shadow_raw_velocity):
    """Along a 0.05 s coupled run (CRTS II, sine irregularities) the new ``_rail_state`` and
    ``_wheel_loads`` give, at every call, bitwise (tolerance 0) the results of the old ones
    evaluated on the same provider state: rail state (six fields), outputs cache and
    velocity-filter state, per-wheel loads s, fy, fz, e. Variants: unfiltered rail velocities
    (END), and START with the track sub-cycled every 2nd step and the 500 Hz velocity filter
    (extrapolated rail state between track steps)."""
    if variant == "raw_velocity":
        (model, prov, rec, res), log = shadow_raw_velocity
    else:
        (model, prov, rec, res), log = _run("shadow", START_SUBSTEPS_FILTER, sine_irregularities())
    assert res.end_time == pytest.approx(DURATION)
    n_rs = sum(1 for k, _, _ in log if k == "rail_state")
    n_wl = sum(1 for k, _, _ in log if k == "wheel_loads")
    assert n_rs >= round(DURATION / DT) and n_wl >= round(DURATION / DT)
    bad = [(i, k) for i, (k, same, _) in enumerate(log) if not same]
    assert not bad, bad[:5]
    # the compared values are not trivial: every rail-state row non-zero (velocities included)
    # at the end of the run, wheel loads of the order of the static load
    assert [m for k, _, m in log if k == "rail_state"][-1] > 0.0
    assert min(m for k, _, m in log if k == "wheel_loads") > 1.0e4


# ----------------------------------------------------------------------------- per call
@pytest.fixture(scope="module")
def provider(shadow_raw_velocity):
    """The provider of the raw-velocity shadow run with the new glue, and the engine state of
    its last step."""
    (model, prov, rec, res), _ = shadow_raw_velocity
    del prov._rail_state, prov._wheel_loads           # back to the class methods (new glue)
    return prov, model.state()


def _perturbed_track(prov, seed):
    rng = np.random.default_rng(seed)
    st = prov.track.stepper
    st.u[:] += 1e-5 * rng.standard_normal(st.u.size)
    st.v[:] += 1e-3 * rng.standard_normal(st.v.size)


@pytest.mark.parametrize("cutoff,substeps", [(0.0, 1), (float("inf"), 1), (500.0, 1),
                                             (500.0, 3)])
def test_rail_state_per_call_equals_old(provider, cutoff, substeps):
    """Same track state, same sample points: the new ``_rail_state`` gives the old RailState
    (all six fields) and the old outputs cache bitwise (tolerance 0), over 5 consecutive calls
    (the velocity filter state carries over), for each velocity path and for sub-cycling."""
    from dataclasses import replace
    prov, _ = provider
    opts0 = prov.options
    saved = (prov._vel_filt, prov._acc_n, prov.track.stepper.x.copy(), prov._vel_gain)
    try:
        prov.options = replace(opts0, rail_velocity_cutoff=cutoff, substeps=substeps,
                               contact_time=ContactTime.START if substeps > 1
                               else opts0.contact_time)
        prov._vel_gain = (1.0 - np.exp(-2.0 * np.pi * cutoff * prov.dt) if np.isfinite(cutoff)
                          else 1.0)
        prov._acc_n = 2 if substeps > 1 else 0
        filt = {"old": None, "new": None}
        for k in range(5):
            _perturbed_track(prov, k)
            prov._vel_filt = filt["old"]
            old = _ref_rail_state(prov)
            cache_old = tuple(a.copy() for a in prov._rs_cache)
            filt["old"] = None if prov._vel_filt is None else prov._vel_filt.copy()
            prov._vel_filt = filt["new"]
            new = prov._rail_state()
            filt["new"] = None if prov._vel_filt is None else prov._vel_filt.copy()
            assert type(new) is PackedRailState
            for f in RAIL_STATE_ROWS:
                np.testing.assert_array_equal(getattr(new, f), getattr(old, f), err_msg=f)
            for a, b in zip(prov._rs_cache, cache_old):
                np.testing.assert_array_equal(a, b)
            assert np.abs(new.lateral).max() > 0 and np.abs(new.roll).max() > 0
            if cutoff > 0:
                assert np.abs(new.lateral_velocity).max() > 0
            # handed to the contact, the kernel sees the same values
            prov.contact.rail_state = new
            np.testing.assert_array_equal(prov.contact._rail_packed,
                                          np.stack([getattr(old, f) for f in RAIL_STATE_ROWS]))
    finally:
        prov.options = opts0
        prov._vel_filt, prov._acc_n, prov._vel_gain = saved[0], saved[1], saved[3]
        prov.track.stepper.x[:] = saved[2]


def test_wheel_loads_per_call_equals_old(provider, monkeypatch):
    """After a contact evaluation on a perturbed track, the new ``_wheel_loads`` returns the
    old s, fy, fz, e bitwise (tolerance 0), as fresh arrays that the next evaluation does not
    overwrite; also on a vertical-only track model (fy zero) and for a contact that only has
    ``rail_loads()`` (numpy fallback)."""
    prov, state = provider
    saved = prov.track.stepper.x.copy()
    try:
        for k in range(3):
            _perturbed_track(prov, 10 + k)
            c = prov.contact
            c.rail_state = prov._rail_state()
            c.compute(0.05, state)
            old = _ref_wheel_loads(prov)
            new = prov._wheel_loads()
            for a, b in zip(new, old):
                np.testing.assert_array_equal(a, b)
            assert np.abs(new[3]).max() > 0 and np.abs(new[2]).max() > 1e4
            keep = [a.copy() for a in new]
            _perturbed_track(prov, 20 + k)
            c.rail_state = prov._rail_state()
            c.compute(0.05, state)
            for a, b in zip(new, keep):
                np.testing.assert_array_equal(a, b)       # not views of reused buffers
        monkeypatch.setattr(prov.track.model, "lateral", False)
        prov._glue = None                       # the buffers cache the track's lateral flag
        old, new = _ref_wheel_loads(prov), prov._wheel_loads()
        for a, b in zip(new, old):
            np.testing.assert_array_equal(a, b)
        assert not np.any(new[1]) and np.abs(new[2]).max() > 1e4
        monkeypatch.undo()
        # a duck-typed contact with only rail_loads(): the numpy fallback, same result
        monkeypatch.setattr(prov, "contact", types.SimpleNamespace(rail_loads=c.rail_loads))
        prov._glue = None
        assert prov._glue_buffers().views is None
        old, new = _ref_wheel_loads(prov), prov._wheel_loads()
        for a, b in zip(new, old):
            np.testing.assert_array_equal(a, b)
        monkeypatch.undo()
        prov._glue = None
    finally:
        prov.track.stepper.x[:] = saved


# ----------------------------------------------------------------------------- new API
def test_rail_load_resultants_is_the_resultant_of_parallel_forces():
    """Statics: two vertical point loads F0, F1 on a rail at lateral positions y0, y1 (field
    side +) have the resultant F0 + F1 at e = s (y0 F0 + y1 F1) / (F0 + F1), s = +1 on the left
    rail and -1 on the right (e positive to the left); its moment equals the sum of the point
    moments (rel. 1e-15, round-off). Lateral forces add. No load: e = 0. Hand values."""
    f = np.zeros((1, 2, 2, 3))
    lat = np.zeros((1, 2, 2))
    # left wheel: tread 30 kN at +5 mm, flange 10 kN at -20 mm; right: tread only, 25 kN at +3 mm
    f[0, 0, 0] = (100.0, -200.0, -30e3)
    f[0, 0, 1] = (50.0, -4000.0, -10e3)
    f[0, 1, 0] = (-80.0, 300.0, -25e3)
    lat[0, 0] = (5e-3, -20e-3)
    lat[0, 1] = (3e-3, 0.7)           # unloaded flange point: position must not matter
    r = rail_load_resultants(f, lat)
    assert r.shape == (3, 1, 2)
    assert r[0, 0, 0] == -4200.0 and r[0, 0, 1] == 300.0
    assert r[1, 0, 0] == -40e3 and r[1, 0, 1] == -25e3
    e_left = (5e-3 * 30e3 - 20e-3 * 10e3) / 40e3          # = -1.25 mm
    assert r[2, 0, 0] == pytest.approx(e_left, rel=1e-15)
    assert r[2, 0, 1] == pytest.approx(-3e-3, rel=1e-15)
    assert r[2, 0, 0] * r[1, 0, 0] == pytest.approx(-(5e-3 * 30e3 - 20e-3 * 10e3), rel=1e-15)
    f[0, 1] = 0.0
    assert rail_load_resultants(f, lat)[2, 0, 1] == 0.0
    with pytest.raises(DefinitionError):
        rail_load_resultants(f[..., :2], lat)
    with pytest.raises(DefinitionError):
        rail_load_resultants(f, lat[:, :, :1])


def test_compiled_resultants_equal_the_numpy_function(provider):
    """``WheelRailContact.rail_load_resultants`` (compiled) equals the pure numpy function on
    the contact's rail loads bitwise (tolerance 0: same operations), including wheels with one
    point lifted off; a NUMPY-kernel contact uses the numpy function; bad ``out`` raises."""
    prov, _ = provider
    c = prov.contact
    rl = c.rail_loads()
    ref = rail_load_resultants(rl["force_track [N]"], rl["rail_lateral [m]"])
    got = c.rail_load_resultants()
    np.testing.assert_array_equal(got, ref)
    assert np.abs(ref[2]).max() > 0
    # random loads with some lift-off (zero rows) through the same work arrays
    rng = np.random.default_rng(3)
    saved = (c._pvec.copy(), c._pt.copy())
    try:
        c._pvec[..., 3, :] = rng.standard_normal(c._pvec[..., 3, :].shape) * 1e4
        c._pvec[0, 1, :, 3, :] = 0.0
        c._pvec[1, 0, 1, 3, :] = 0.0
        c._pt[...] = rng.standard_normal(c._pt.shape) * 1e-2
        rl = c.rail_loads()
        ref = rail_load_resultants(rl["force_track [N]"], rl["rail_lateral [m]"])
        out = np.empty((3, c.n_wheelsets, 2))
        assert c.rail_load_resultants(out) is out
        np.testing.assert_array_equal(out, ref)
        assert out[2, 0, 1] == 0.0
        s, ft, lat = c.rail_load_buffers()
        np.testing.assert_array_equal(ft, rl["force_track [N]"])
        np.testing.assert_array_equal(lat, rl["rail_lateral [m]"])
        np.testing.assert_array_equal(s, rl["s [m]"])
    finally:
        c._pvec[...], c._pt[...] = saved
    with pytest.raises(DefinitionError):
        c.rail_load_resultants(np.empty((3, c.n_wheelsets + 1, 2)))
    with pytest.raises(DefinitionError):
        c.rail_load_resultants(np.empty((3, 2, c.n_wheelsets)).transpose(0, 2, 1))


def test_packed_rail_state_and_the_contact_setter():
    """PackedRailState: fields are views of one (6, W, 2) array, cannot be rebound, bad shapes
    raise. The contact copies an assigned state (no aliasing), checks W, still takes a plain
    RailState (also one made of views of its own buffer), and its ``rail_state`` shows what the
    kernel reads."""
    from vtihomolog.definitions import load_vehicle
    from vtihomolog.track.track_loader import load_track

    p = PackedRailState.zeros(2)
    assert p.packed.shape == (6, 2, 2)
    p.packed[1, 0, 1] = 7.0
    assert p.vertical[0, 1] == 7.0
    with pytest.raises(AttributeError):
        p.lateral = np.zeros((2, 2))
    with pytest.raises(DefinitionError):
        PackedRailState(np.zeros((5, 2, 2)))
    with pytest.raises(DefinitionError):
        PackedRailState(np.zeros((6, 2, 3)))

    vehicle = load_vehicle("lrv_magalhaes2016", "simple")
    c = WheelRailContact.for_vehicle(vehicle, load_track("tangent_500m"),
                                     settings=ContactSettings(kernel=Kernel.NUMPY), origin_s=20.0)
    W = c.n_wheelsets
    rng = np.random.default_rng(0)
    src = PackedRailState(rng.standard_normal((6, W, 2)))
    c.rail_state = src
    np.testing.assert_array_equal(c._rail_packed, src.packed)
    src.packed[...] = 0.0                                   # the contact holds a copy
    assert np.abs(c._rail_packed).min() > 0.0
    np.testing.assert_array_equal(c.rail_state.packed, c._rail_packed)
    with pytest.raises(DefinitionError):
        c.rail_state = PackedRailState.zeros(W + 1)
    with pytest.raises(DefinitionError):
        c.rail_state = RailState(*(np.zeros((W, 3)),) * 6)
    with pytest.raises(DefinitionError):
        c.rail_state = np.zeros((6, W, 2))
    vals = rng.standard_normal((6, W, 2))
    c.rail_state = RailState(*vals)
    np.testing.assert_array_equal(c._rail_packed, vals)
    view = c.rail_state                                     # swap two rows through views
    c.rail_state = RailState(view.vertical, view.lateral, *(getattr(view, f)
                                                            for f in RAIL_STATE_ROWS[2:]))
    np.testing.assert_array_equal(c._rail_packed[0], vals[1])
    np.testing.assert_array_equal(c._rail_packed[1], vals[0])
