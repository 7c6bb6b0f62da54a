"""Time step vs cost and accuracy of whole runs: can a larger step buy the real-time factor?

Usage::

    python benchmarks/bench_dt.py [--variant simple detailed] [--structure crts_ii]
                                  [--dts 1e-4 2.5e-4 5e-4] [--friction-scale 1 10]
                                  [--start 1500] [--distance 30]

Runs ``lrv_magalhaes2016`` over the same stretch (default: 30 m from s = 1500 m of
``mountain_3km`` at 50 km/h, the entry of the R 150 m curve with flange contact) at each time step,
and for the detailed variant optionally with the velocity tolerances v0, v1 of the clearance
joints' friction (seed 003 Eq. (6); 1e-4 / 1e-3 m/s in the vehicle file, unconfirmed) scaled.
Prints per run the real-time factor, Newton iterations and Jacobian updates per step, and the
largest relative deviations from the first run of its variant (the reference: smallest step,
scale 1) of the 20 Hz low-pass filtered wheel forces Y, Q (maximum per wheel, relative to the
reference maximum) and accelerations (maximum absolute value), the band EN 14363 assesses forces
in. The machine is shared: compare within one call.
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np


def run_once(variant, structure, dt, friction_scale, start, distance, speed_kmh):
    from vtihomolog.definitions import load_vehicle
    from vtihomolog.simulate import run_case
    from vtihomolog.track.track_loader import load_track
    veh = load_vehicle("lrv_magalhaes2016", variant)
    if friction_scale != 1.0:
        cj = tuple(dataclasses.replace(c, v0=c.v0 * friction_scale, v1=c.v1 * friction_scale)
                   for c in veh.clearance_joints)
        veh = dataclasses.replace(veh, clearance_joints=cj)
    tr = dataclasses.replace(load_track("mountain_3km"), structure=structure)
    return run_case(veh, tr, speed_kmh / 3.6, None, None, dt=dt, start=start, distance=distance,
                    settle_time=0.5)


def filtered_statistics(res) -> dict:
    """Maximum of the 20 Hz low-pass filtered Y, Q per wheel [N] and |acceleration| per
    measuring point [m/s^2] (zero-phase filter, 50 ms end transients left out)."""
    from vtihomolog.assess.filters import FilterSpec, FilterType, apply_filter
    lp = FilterSpec(FilterType.LOWPASS, f_high=20.0, order=4)
    df = res.to_pandas()
    fs = 1.0 / float(np.median(np.diff(df.index.to_numpy())))
    n = int(round(0.05 * fs))
    out = {}
    for c in df.columns:
        if c.endswith((".Y [N]", ".Q [N]")) or ".acc_" in c:
            x = apply_filter(df[c].to_numpy(), fs, lp)[n:-n]
            out[c] = float(np.abs(x).max()) if ".acc_" in c else float(x.max())
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", nargs="+", default=["simple", "detailed"])
    ap.add_argument("--structure", default="crts_ii")
    ap.add_argument("--dts", nargs="+", type=float, default=[1e-4, 2.5e-4, 5e-4])
    ap.add_argument("--friction-scale", nargs="+", type=float, default=[1.0, 10.0],
                    help="scales of the clearance joints' v0, v1 (detailed variant only)")
    ap.add_argument("--start", type=float, default=1500.0)
    ap.add_argument("--distance", type=float, default=30.0)
    ap.add_argument("--speed", type=float, default=50.0, help="km/h")
    a = ap.parse_args(argv)
    rows = []
    for variant in a.variant:
        scales = a.friction_scale if variant == "detailed" else [1.0]
        ref = None
        for scale in scales:
            for dt in a.dts:
                res = run_once(variant, a.structure, dt, scale, a.start, a.distance, a.speed)
                sv = res.solver
                steps = max(int(sv.get("steps") or 0), 1)
                row = {"variant": variant, "dt [s]": dt, "friction_scale": scale,
                       "success": res.success, "rtf": res.wall_time / max(res.simulated_time, 1e-12),
                       "newton/step": (sv.get("newton_iterations") or 0) / steps,
                       "jacobians/step": (sv.get("jacobian_updates") or 0) / steps}
                if res.success:
                    st = filtered_statistics(res)
                    if ref is None:
                        ref = st
                    dev = {k: (st[k] - ref[k]) / max(abs(ref[k]), 1e-9) for k in ref}
                    forces = {k: v for k, v in dev.items() if k.endswith("[N]")}
                    accs = {k: v for k, v in dev.items() if ".acc_" in k}
                    kf = max(forces, key=lambda k: abs(forces[k]))
                    ka = max(accs, key=lambda k: abs(accs[k]))
                    row.update({"worst force": f"{kf.split(' ')[0]} {forces[kf]:+.1%}",
                                "worst acceleration": f"{ka.split(' ')[0]} {accs[ka]:+.1%}"})
                rows.append(row)
                print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                               for k, v in row.items()), flush=True)
    return rows


if __name__ == "__main__":
    main()
