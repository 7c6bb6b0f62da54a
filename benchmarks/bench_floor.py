"""The floor of a coupled run step: what a run and the seed-003 study would cost with parts free.

Usage::

    python benchmarks/bench_floor.py [--distance 10] [--dt 2.5e-4] [--study-seconds 968]
                                     [--workers 2]

Answers "how far can trimming go" for issue 4 (detailed LRV on CRTS II, real-time factor <= 2)
and issue 6 (the study in <= 30 min on 2 cores) from measurements of one process:

1. For the simple and the detailed LRV on bench_step_budget's stretch (10 m from s = 1500 m of
   ``mountain_3km`` at 50 km/h, CRTS II), Exudyn's own CPU-time split (its ``Python`` timer is
   every callback of ours) and wall timers around our parts: the unloaded track step, the
   compiled implicit rail side, the Newton start and the clearance forces (pre-Newton callback).
   Exudyn's timers exist only in its range-checked module, so this script selects it (session
   10: up to 20 % slower than the fast module the runs use; the bounds are approximate).
2. One contact evaluation of the four wheelsets: calls captured from a rigid-track run of the
   simple LRV on the same stretch, each timed in a loop (median); the implicit rail side makes
   ``1 + rail solves`` of them per step (counted in the flexible runs).
3. Per variant, the cost per accepted step [us] and real-time factor (a) as measured, (b) with
   all of our Python between the kernels free (Exudyn's own work + the compiled track and rail
   side + Newton start + clearance forces), (c) with the flexible track free as well (Exudyn +
   the contact evaluations + Newton start + clearance forces); and the study's wall time on
   ``--workers`` from them (``--study-seconds`` simulated per model, worker time divided by the
   workers; the detailed runs' halved steps are not counted).

Prints the table; nothing is written. Run on an otherwise idle machine.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import os
import time

# the part timers and the switch for Exudyn's timers are bench_step_budget's (same folder)
from bench_step_budget import exudyn_timers, timed, with_exudyn_timers


def _exudyn_split(text: str) -> tuple[float, float]:
    """(total, Python) CPU seconds from Exudyn's printed timer statistics."""
    timers = exudyn_timers(text)
    python = None if timers is None else dict(timers[1]).get("Python")
    if python is None:
        raise RuntimeError("Exudyn printed no CPU-time statistics (is the checked module in use?)")
    return timers[0], python


def measure_step(variant: str, distance: float, dt: float, start: float = 1500.0) -> dict:
    """Exudyn's split and our part timers for one run on CRTS II, per accepted step [s]."""
    from vtihomolog.engine import connector_uf, model
    from vtihomolog.simulate import run_case
    from vtihomolog.track.flexible import _coupled_kernel, coupling, stepper
    from vtihomolog.track.track_loader import load_track

    spent: dict[str, float] = {}
    seen: dict[str, object] = {}
    parts = [(stepper.NewmarkStepper, "begin_step", "unloaded track step"),
             (_coupled_kernel, "implicit_rail_side", "implicit rail side"),
             (connector_uf._ResidualForces, "__call__", "clearance forces"),
             (model._PreviousStart, "__call__", "Newton start")]
    originals = [(o, n, timed(o, n, lab, spent)) for o, n, lab in parts]
    compute = coupling.FlexibleTrackContact.compute

    def remember(self, t, state):
        seen["coupling"] = self
        return compute(self, t, state)
    coupling.FlexibleTrackContact.compute = remember
    settings = model.EngineModel._settings
    model.EngineModel._settings = with_exudyn_timers(settings)
    printed = io.StringIO()
    try:
        tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
        with contextlib.redirect_stdout(printed):
            res = run_case("lrv_magalhaes2016", tr, 50 / 3.6, variant, None, dt=dt, start=start,
                           distance=distance, settle_time=0.5)
    finally:
        for o, n, fn in originals:
            setattr(o, n, fn)
        coupling.FlexibleTrackContact.compute = compute
        model.EngineModel._settings = settings
    steps = max(int(res.solver["steps"]), 1)
    total, python = _exudyn_split(printed.getvalue())
    out = {k: v / steps for k, v in spent.items()}
    out.update(total=total / steps, python=python / steps, exudyn_own=(total - python) / steps,
               simulated=res.simulated_time, steps=steps,
               evaluations=1.0 + seen["coupling"].rail_solves / steps)
    return out


def contact_evaluation_time(distance: float, dt: float, start: float = 1500.0) -> float:
    """Median wall time [s] of one compiled contact evaluation of the four wheelsets."""
    import numpy as np

    from vtihomolog.contact import wheel_rail
    from vtihomolog.simulate import run_case
    from vtihomolog.track.track_loader import load_track

    captured = []
    compute = wheel_rail.WheelRailContact.compute
    calls = [0]

    def capture(self, t, state):
        calls[0] += 1
        if calls[0] % 200 == 0 and len(captured) < 20 and self._fn is not None:
            captured.append((self, self._start_evaluation(t), [
                np.array(a, copy=True) for a in (self.bodies, state.position, state.rotation,
                                                 state.velocity, state.angular_velocity,
                                                 self._rail_packed, self._s, self._hint)]))
        return compute(self, t, state)
    wheel_rail.WheelRailContact.compute = capture
    try:
        tr = dataclasses.replace(load_track("mountain_3km"), structure=None)
        run_case("lrv_magalhaes2016", tr, 50 / 3.6, "simple", None, dt=dt, start=start,
                 distance=distance, settle_time=0.5)
    finally:
        wheel_rail.WheelRailContact.compute = compute
    if not captured:
        raise RuntimeError("no contact evaluation captured (compiled contact path not in use?)")
    times = []
    for c, n_it, (idx, P, R, V, W, rail, s, hint) in captured:
        force = np.zeros((P.shape[0], 3))
        torque = np.zeros((P.shape[0], 3))

        def call():
            # s and hint are updated by the evaluation: every call starts from the captured ones
            c._fn(*c._static, idx, P, R, V, W, rail, s.copy(), hint.copy(), n_it, c._ws, c._pt,
                  c._pvec, c._F, c._T, force, torque, c._alarm)
        call()
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(200):
                call()
            best = min(best, (time.perf_counter() - t0) / 200)
        times.append(best)
    return float(np.median(times))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distance", type=float, default=10.0)
    ap.add_argument("--dt", type=float, default=2.5e-4)
    ap.add_argument("--study-seconds", type=float, default=968.0,
                    help="simulated seconds per model in the study [s]")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    # Exudyn's timers exist only in its checked module, chosen when vtihomolog.engine is imported
    os.environ["VTIHOMOLOG_EXUDYN_CHECKS"] = "1"
    steps = {v: measure_step(v, a.distance, a.dt) for v in ("simple", "detailed")}
    t_contact = contact_evaluation_time(a.distance, a.dt)
    print(f"dt {a.dt:g} s; one contact evaluation of the four wheelsets: {1e6 * t_contact:.1f} us")
    rows = {}
    for v, m in steps.items():
        vehicle = m["exudyn_own"] + m.get("Newton start", 0.0) + m.get("clearance forces", 0.0)
        track = m.get("unloaded track step", 0.0) + m.get("implicit rail side", 0.0)
        glue = m["python"] - track - m.get("Newton start", 0.0) - m.get("clearance forces", 0.0)
        rows[v] = {"measured": m["total"], "without our Python": vehicle + track,
                   "without Python and track": vehicle + m["evaluations"] * t_contact}
        print(f"{v}: {m['steps']} steps; per step [us]: Exudyn's own {1e6 * m['exudyn_own']:.0f}, "
              f"track + rail side {1e6 * track:.0f}, Newton start "
              f"{1e6 * m.get('Newton start', 0.0):.0f}, clearance forces "
              f"{1e6 * m.get('clearance forces', 0.0):.0f}, other Python {1e6 * glue:.0f}; "
              f"{m['evaluations']:.2f} contact evaluations per step")
    print(f"{'assumed free':28s} {'simple us (RTF)':>18s} {'detailed us (RTF)':>19s} "
          f"{'study on ' + str(a.workers) + ' workers':>20s}")
    for key in ("measured", "without our Python", "without Python and track"):
        s, d = rows["simple"][key], rows["detailed"][key]
        study = a.study_seconds * (s + d) / a.dt / a.workers
        print(f"{key:28s} {1e6 * s:9.0f} ({s / a.dt:4.2f}) {1e6 * d:10.0f} ({d / a.dt:4.2f}) "
              f"{study / 60:17.1f} min")
    return rows


if __name__ == "__main__":
    main()
