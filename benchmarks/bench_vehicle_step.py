"""Cost of the vehicle side of a run: detailed LRV on rigid track (Exudyn step only).

Usage::

    python benchmarks/bench_vehicle_step.py [--distance 20] [--dt 1e-4] [--repeat 1]
        [--profile] [--timers] [--save FILE.parquet] [--compare FILE.parquet]
        [--newton-tolerance N] [--newton-start previous|zero]
        [--evaluation pre_newton|user_function]

Case: ``run_case("lrv_magalhaes2016", mountain_3km with structure=None (rigid), 50 km/h,
"detailed", start=1500 m, settle_time=0.5 s)``, the case of the morning measurement (60 m:
48 200 steps at dt = 1e-4 s). Prints per run: real-time factor (solver wall time / simulated
time), wall and process CPU time, steps, Newton iterations (and per step), Jacobian updates,
wall time per Newton iteration [us], and the clearance force evaluations (per step and per
iteration) and Jacobian calls. ``--profile`` runs one case under cProfile and prints the top
functions; ``--timers`` prints Exudyn's own timer breakdown (``show.computationTime``; only the
checked module has timers: run with ``VTIHOMOLOG_EXUDYN_CHECKS=1``); ``--save`` stores the wheel
forces Q, Y (``res.to_pandas()``) and ``--compare`` prints their largest difference from a
stored run as a fraction of each channel's range. Note (docs/performance.md, "Vehicle step"):
the run is chaotic at that level -- a Newton tolerance of 9.9 instead of 10 N already moves
single samples by ~20 % of the range -- so only bitwise-identical changes give 0 % there;
compare statistics otherwise. ``--newton-start`` / ``--evaluation`` override the engine's
defaults (``EngineOptions.newton_start``, ``connector_uf.DEFAULT_EVALUATION``).

A shared 2-core machine scatters wall times by +-30 %: interleave before/after runs.
"""
from __future__ import annotations

import argparse
import dataclasses
import time


def _capture_model(holder: dict, timers: bool, newton_start: str | None = None):
    """Wrap the engine's model builder so that the run's EngineModel is kept (for the counts),
    optionally with another ``EngineOptions.newton_start``."""
    import vtihomolog.engine as eng
    base = eng.build_vehicle_model

    def build(vehicle, speed=0.0, options=None, *a, **kw):
        if newton_start is not None:
            from vtihomolog.engine.model import EngineOptions, NewtonStart
            options = dataclasses.replace(options or EngineOptions(),
                                          newton_start=NewtonStart(newton_start))
        model = base(vehicle, speed, options, *a, **kw)
        holder.setdefault("models", []).append(model)
        if timers:
            s0 = model._settings

            def settings(*sa, **skw):
                ss = s0(*sa, **skw)
                if sa or skw.get("dt") is not None:
                    ss.show.computationTime = True
                return ss
            model._settings = settings
        return model
    eng.build_vehicle_model = build
    return base


def run_once(distance: float, dt: float, timers: bool = False, newton_start: str | None = None,
             evaluation: str | None = None, **kw):
    """One run of the case; returns (RunResult, dict of figures).

    ``newton_start`` ("previous" / "zero") and ``evaluation`` ("pre_newton" /
    "user_function") override the engine defaults (``EngineOptions.newton_start``,
    ``connector_uf.DEFAULT_EVALUATION``); None keeps them (and works with older trees).
    """
    import vtihomolog.engine as eng
    from vtihomolog.simulate import run_case
    from vtihomolog.track.track_loader import load_track

    if evaluation is not None:
        from vtihomolog.engine import connector_uf
        connector_uf.DEFAULT_EVALUATION = connector_uf.ForceEvaluation(evaluation)
    holder: dict = {}
    base = _capture_model(holder, timers, newton_start)
    try:
        tr = dataclasses.replace(load_track("mountain_3km"), structure=None)
        t0, c0 = time.perf_counter(), time.process_time()
        res = run_case("lrv_magalhaes2016", tr, 50 / 3.6, "detailed", None, dt=dt, start=1500.0,
                       distance=distance, settle_time=0.5, **kw)
        total, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        eng.build_vehicle_model = base
    # the run builds more than one model (statics for the static wheel loads): take the one
    # whose clearance user functions were called most
    models = holder.get("models", [])
    model = max(models, key=lambda m: getattr(getattr(m, "_clearance_uf", None), "calls", -1),
                default=None)
    s = res.solver
    it = max(int(s.get("newton_iterations", 0)), 1)
    steps = max(int(s.get("steps", 0)), 1)
    fig = {"ok": res.success, "rtf": res.wall_time / res.simulated_time, "wall [s]": res.wall_time,
           "total [s]": total, "cpu total [s]": cpu, "steps": steps, "newton": it, "newton/step": it / steps,
           "jacobian_updates": int(s.get("jacobian_updates", 0)),
           "us/iteration": 1e6 * res.wall_time / it}
    uf = getattr(model, "_clearance_uf", None) if model is not None else None
    if uf is not None:
        fig["uf_force_calls"] = uf.calls
        fig["uf_force/step"] = uf.calls / steps
        fig["uf_force/iteration"] = uf.calls / it
        fig["uf_jacobian_calls"] = uf.jacobian_calls
    return res, fig


def wheel_forces(res):
    """Q and Y columns of a run's output table."""
    df = res.to_pandas()
    cols = [c for c in df.columns if c.endswith(".Q [N]") or c.endswith(".Y [N]")]
    return df[cols]


def compare(res, path: str) -> float:
    """Largest |difference| of Q, Y from a stored run, as a fraction of each channel's range."""
    import numpy as np
    import pandas as pd
    a = wheel_forces(res)
    b = pd.read_parquet(path)
    n = min(len(a), len(b))
    worst = 0.0
    for c in b.columns:
        x, y = a[c].to_numpy()[:n], b[c].to_numpy()[:n]
        rng = float(np.ptp(y))
        d = float(np.max(np.abs(x - y))) / rng if rng > 0 else float(np.max(np.abs(x - y)))
        worst = max(worst, d)
    print(f"compare with {path}: {len(b.columns)} channels, {n} samples (run {len(a)}, stored "
          f"{len(b)}); largest |dQ|, |dY| / range = {100 * worst:.4f} %")
    return worst


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distance", type=float, default=20.0, help="recorded distance [m]")
    ap.add_argument("--dt", type=float, default=1e-4, help="time step [s]")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--profile", action="store_true", help="one run under cProfile")
    ap.add_argument("--timers", action="store_true", help="Exudyn's timer breakdown")
    ap.add_argument("--save", help="store Q, Y of the (last) run as parquet")
    ap.add_argument("--compare", help="compare Q, Y with a stored parquet")
    ap.add_argument("--newton-tolerance", type=float, default=None, help="[N]")
    ap.add_argument("--newton-start", choices=["previous", "zero"], default=None,
                    help="EngineOptions.newton_start (default: the engine's)")
    ap.add_argument("--evaluation", choices=["pre_newton", "user_function"], default=None,
                    help="clearance force evaluation (default: the engine's)")
    a = ap.parse_args(argv)
    kw = {"newton_start": a.newton_start, "evaluation": a.evaluation}
    if a.newton_tolerance is not None:
        kw["newton_tolerance"] = a.newton_tolerance
    out = []
    for _ in range(a.repeat):
        if a.profile:
            import cProfile
            import pstats
            pr = cProfile.Profile()
            pr.enable()
            res, fig = run_once(a.distance, a.dt, a.timers, **kw)
            pr.disable()
            pstats.Stats(pr).sort_stats("tottime").print_stats(25)
        else:
            res, fig = run_once(a.distance, a.dt, a.timers, **kw)
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in fig.items()), flush=True)
        out.append(fig)
    if a.save:
        wheel_forces(res).to_parquet(a.save)
    if a.compare:
        compare(res, a.compare)
    return out


if __name__ == "__main__":
    main()
