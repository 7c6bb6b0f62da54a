"""Real-time factor of whole runs (``run_case``) on a flexible track vs the rigid-track baseline.

Usage::

    python benchmarks/bench_run.py [--variant detailed] [--structure crts_ii] [--track mountain_3km]
                                   [--start 1500] [--distance 10] [--dt 1e-4] [--repeat 1]
                                   [--profile]

Runs the vehicle ``lrv_magalhaes2016`` (variant) through the same stretch of track twice per
repetition, interleaved: on rigid track (the baseline, measured in the same invocation) and on
the flexible structure with the run defaults (implicit rail side, ``DEFAULT_RAIL_ITERATIONS``),
and prints the real-time factor (solver wall time / simulated time, settling included), the
same with the solver's process CPU time (``cpu_rtf``: steadier on a shared machine), the
steps, Newton iterations and Jacobian updates of each. The default stretch, 10 m from
s = 1493 m of ``mountain_3km`` at 50 km/h, is the entry of the R 150 m curve with flange
contact on the leading wheelsets. The machine is shared: repeat and compare within one call.
"""
from __future__ import annotations

import argparse
import dataclasses
import time


def run_once(variant, structure, track, start, distance, dt, speed_kmh):
    from vtihomolog.simulate import run_case
    from vtihomolog.track.track_loader import load_track
    tr = dataclasses.replace(load_track(track), structure=structure)
    t0 = time.perf_counter()
    res = run_case("lrv_magalhaes2016", tr, speed_kmh / 3.6, variant, None, dt=dt, start=start,
                   distance=distance, settle_time=0.5)
    wall = time.perf_counter() - t0
    return {"structure": structure or "rigid", "success": res.success,
            "rtf": res.wall_time / max(res.simulated_time, 1e-12),
            "cpu_rtf": (res.solver.get("cpu_time") or float("nan")) / max(res.simulated_time, 1e-12),
            "wall_total [s]": wall,
            "simulated [s]": res.simulated_time, **{k: res.solver.get(k) for k in
                                                     ("steps", "newton_iterations", "jacobian_updates")}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="detailed", choices=["simple", "detailed"])
    ap.add_argument("--structure", default="crts_ii")
    ap.add_argument("--track", default="mountain_3km")
    ap.add_argument("--start", type=float, default=1500.0)
    ap.add_argument("--distance", type=float, default=10.0)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--speed", type=float, default=50.0, help="km/h")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--profile", action="store_true",
                    help="profile the flexible run (cProfile, 25 entries by own time)")
    a = ap.parse_args(argv)
    rows = []
    for _ in range(a.repeat):
        for structure in (None, a.structure):
            prof = None
            if a.profile and structure is not None:
                import cProfile
                prof = cProfile.Profile()
                prof.enable()
            r = run_once(a.variant, structure, a.track, a.start, a.distance, a.dt, a.speed)
            if prof is not None:
                import pstats
                prof.disable()
                pstats.Stats(prof).sort_stats("tottime").print_stats(25)
            rows.append(r)
            print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()),
                  flush=True)
    return rows


if __name__ == "__main__":
    main()
