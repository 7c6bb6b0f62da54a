"""Where the time of a run step goes: the per-step cost of each part of a whole run.

Usage::

    python benchmarks/bench_step_budget.py [--variant detailed] [--structure crts_ii]
                                           [--start 1500] [--distance 10] [--dt 1e-4]
                                           [--exudyn-timers]

Runs ``lrv_magalhaes2016`` through the stretch (default: 10 m from s = 1500 m of ``mountain_3km``
at 50 km/h, the entry of the R 150 m curve with flange contact; ``--structure rigid`` for rigid
track) with timers wrapped around the parts of a step, and prints their wall time per accepted
step [us] and as real-time factor (part wall time / simulated time):

* ``wheel-rail contact``: the contact evaluations made as Python calls (rigid track: one per
  step; flexible track: only with ``coupling.FUSED_IMPLICIT_STEP`` False or off-grid calls);
* ``track: unloaded step``: the flexible track's unloaded Newmark step (window shift and
  :meth:`NewmarkStepper.begin_step`);
* ``implicit rail side (compiled)``: the one compiled call of the rest of a coupled step (three
  contact evaluations, contact stiffness, local solves, loaded update;
  ``_coupled_kernel.implicit_rail_side``); ``track: local solves`` / ``track: loaded update``
  are those calls on the Python path;
* ``coupling + recorder (Python)``: the rest of the engine's pre-step callback (force providers:
  flexible coupling bookkeeping, contact stiffness, rail state packing, recorder, step clock);
* ``clearance joints``: the clearance forces before every Newton residual and their Jacobian
  (detailed variant);
* ``Newton start``: the previous-step start value of every step;
* ``Exudyn (rest)``: the solver call minus all the above (Exudyn's own C++ time: residuals of the
  bodies, joints and force elements, Jacobians, linear solves).

The timers cost ~0.3 us per wrapped call. Run on an otherwise idle machine for absolute numbers.

``--exudyn-timers`` also prints Exudyn's own split of the solver time (its CPU-time statistics,
``show.computationTime``) per accepted step: residuals (``ODE2RHS``, ``AERHS``), Jacobians
(``__jacobianODE2``: includes the compiled clearance Jacobian, which Exudyn calls from there),
factorisations, Newton increments, reaction forces, mass matrices, and ``Python``: all Python
callbacks (pre-step providers, pre-Newton start and clearance forces, post-step check); a name
starting with ``__`` is a part of the timer above it, not an addition. Only
Exudyn's range-checked module keeps these timers, so this option selects it
(``VTIHOMOLOG_EXUDYN_CHECKS=1``; up to 20 % slower than the fast module the runs use in session
10's measurements), for the part timers too.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import os
import re
import time


def timed(owner, name: str, label: str, spent: dict):
    """Replace ``owner.name`` by a wrapper that adds its wall time [s] to ``spent[label]``
    (about 0.3 us per call); returns the original, to put back."""
    fn = getattr(owner, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0.0) + time.perf_counter() - t0
    setattr(owner, name, wrapper)
    return fn


def with_exudyn_timers(settings):
    """An ``EngineModel._settings`` that switches on Exudyn's CPU-time statistics (printed at
    the end of the solve) for the dynamic run, not the statics."""
    def settings_with_timers(self, dt=None, duration=None):
        ss = settings(self, dt, duration)
        if dt is not None:
            ss.show.computationTime = True
            ss.timeIntegration.verboseMode = 1
        return ss
    return settings_with_timers


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="detailed", choices=["simple", "detailed"])
    ap.add_argument("--structure", default="crts_ii", help="track structure, or 'rigid'")
    ap.add_argument("--track", default="mountain_3km")
    ap.add_argument("--start", type=float, default=1500.0)
    ap.add_argument("--distance", type=float, default=10.0)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--speed", type=float, default=50.0, help="km/h")
    ap.add_argument("--exudyn-timers", action="store_true",
                    help="also print Exudyn's timer split (selects its range-checked module)")
    a = ap.parse_args(argv)
    if a.exudyn_timers:
        # the timers exist only in the checked module, chosen when vtihomolog.engine is imported
        os.environ["VTIHOMOLOG_EXUDYN_CHECKS"] = "1"

    from vtihomolog.contact import wheel_rail
    from vtihomolog.engine import connector_uf, model
    from vtihomolog.simulate import run_case
    from vtihomolog.track.flexible import _coupled_kernel, stepper
    from vtihomolog.track.track_loader import load_track

    spent: dict[str, float] = {}

    parts = [(wheel_rail.WheelRailContact, "compute", "wheel-rail contact"),
             (stepper.NewmarkStepper, "begin_step", "track: unloaded step"),
             (_coupled_kernel, "implicit_rail_side", "implicit rail side (compiled)"),
             (stepper.NewmarkStepper, "local_response_into", "track: local solves"),
             (stepper.NewmarkStepper, "finish_step", "track: loaded update"),
             (model.EngineModel, "_apply_providers", "providers (all)"),
             (connector_uf._ResidualForces, "__call__", "clearance joints"),
             (connector_uf._Group, "jacobian", "clearance joints"),
             (connector_uf._Group, "force", "clearance joints"),
             (model._PreviousStart, "__call__", "Newton start")]
    originals = [(o, n, timed(o, n, lab, spent)) for o, n, lab in parts]
    settings = model.EngineModel._settings
    if a.exudyn_timers:
        model.EngineModel._settings = with_exudyn_timers(settings)
    printed = io.StringIO()
    try:
        tr = load_track(a.track)
        tr = dataclasses.replace(tr, structure=None if a.structure == "rigid" else a.structure)
        with contextlib.redirect_stdout(printed) if a.exudyn_timers else contextlib.nullcontext():
            res = run_case("lrv_magalhaes2016", tr, a.speed / 3.6, a.variant, None, dt=a.dt,
                           start=a.start, distance=a.distance, settle_time=0.5)
    finally:
        for o, n, fn in originals:
            setattr(o, n, fn)
        model.EngineModel._settings = settings
    steps = max(int(res.solver["steps"]), 1)
    sim = res.simulated_time
    kernels = ("wheel-rail contact", "track: unloaded step", "implicit rail side (compiled)",
               "track: local solves", "track: loaded update")
    inner = sum(spent.get(k, 0.0) for k in kernels)
    rows = [(k, spent.get(k, 0.0)) for k in kernels]
    rows.append(("coupling + recorder (Python)", spent.get("providers (all)", 0.0) - inner))
    rows += [(k, spent.get(k, 0.0)) for k in ("clearance joints", "Newton start")]
    rest = res.wall_time - spent.get("providers (all)", 0.0) - spent.get("clearance joints", 0.0) \
        - spent.get("Newton start", 0.0)
    rows.append(("Exudyn (rest)", rest))
    module = ", Exudyn's checked module" if a.exudyn_timers else ""
    print(f"{a.variant} LRV, {a.structure}, dt {a.dt:g} s, {steps} steps, simulated {sim:.3g} s, "
          f"solver wall {res.wall_time:.3g} s, real-time factor {res.wall_time / sim:.3g}{module}")
    print(f"{'part':32s} {'us/step':>9s} {'RTF':>7s}")
    for k, v in rows:
        print(f"{k:32s} {1e6 * v / steps:9.1f} {v / sim:7.3f}")
    if a.exudyn_timers:
        print_exudyn_timers(printed.getvalue(), steps, sim)
    return rows


def exudyn_timers(text: str) -> tuple[float, list[tuple[str, float]]] | None:
    """Exudyn's CPU-time statistics as printed at the end of its solve: the total [s] and each
    timer's name and time [s], in printed order; None if there are none (fast module)."""
    total = re.search(r"total time\s*=\s*([0-9.eE+-]+) seconds", text)
    if total is None:
        return None
    seconds = float(total.group(1))
    return seconds, [(name, seconds * float(pct) / 100.0) for name, pct in
                     re.findall(r"^\s*([_A-Za-z0-9/]+)\s*=\s*([0-9.eE+-]+)%", text, re.M)]


def print_exudyn_timers(text: str, steps: int, simulated: float) -> None:
    """Exudyn's CPU-time statistics (printed at the end of its solve) per accepted step [us]."""
    timers = exudyn_timers(text)
    if timers is None:
        print("Exudyn printed no CPU-time statistics (is the checked module in use?)")
        return
    seconds, parts = timers
    print(f"Exudyn's timers (checked module), total {seconds:.3g} s:")
    print(f"{'timer':32s} {'us/step':>9s} {'RTF':>7s}")
    for name, part in parts:
        print(f"{name:32s} {1e6 * part / steps:9.1f} {part / simulated:7.3f}")


if __name__ == "__main__":
    main()
