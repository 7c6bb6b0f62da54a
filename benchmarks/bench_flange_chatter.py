"""One-step contact losses at the flange root and the run's cost against the track step's Newmark rule.

Usage::

    python benchmarks/bench_flange_chatter.py [--variant detailed] [--distance 290]
                                              [--dt 2e-4] [--gammas 0.5 0.55]

Runs the vehicle ``lrv_magalhaes2016`` (variant) as the seed-003 study's 40 km/h run starts
(``mountain_3km`` on ``crts_ii`` from s = 12.46 m, the whole-line campaign's start; its
R 300 m curve begins at s ~ 196 m) once per Newmark gamma of the coupled track step
(``CouplingOptions.newmark_gamma``, beta = gamma / 2), and prints for each: the **one-step
separations** (coupled steps whose contact evaluation finds no contact at a wheel that had one
the step before, ``flexible_track.contact_separations`` of the run metadata: the flange-root
chatter of docs/performance.md "Session 7" and "Session 8"),
the zero-contact samples of the recorded signals, the engine's Newton iterations and Jacobian
updates per step, retried and halved steps, and the CPU time of the run. The first gamma is the
baseline measured in the same invocation (0.5: average acceleration, the rule before
session 8). With 290 m at 2e-4 s each run takes 2-4 min of CPU.
"""
from __future__ import annotations

import argparse
import dataclasses
import time

#: start of the study's runs: the vehicle reference one wheelbase plus 1 m from the track start
STUDY_START = 12.455555555555556


def run_once(variant, gamma, distance, dt, speed_kmh):
    from vtihomolog.simulate import run_case
    from vtihomolog.track.flexible import coupling
    from vtihomolog.track.track_loader import load_track

    tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    options = coupling.CouplingOptions(contact_time=coupling.ContactTime.END, newmark_gamma=gamma)
    c0 = time.process_time()
    res = run_case("lrv_magalhaes2016", tr, speed_kmh / 3.6, variant, None, dt=dt,
                   start=STUDY_START, distance=distance, settle_time=0.5, track_coupling=options)
    cpu = time.process_time() - c0
    sig = res.to_pandas()
    n_cols = [c for c in sig.columns if c.endswith(".contact [-]")]
    zero = int((sig[n_cols].to_numpy() == 0).sum()) if n_cols else -1
    s = res.solver
    steps = max(int(s.get("steps") or 0), 1)
    return {"gamma": gamma, "success": res.success,
            "separations": res.metadata["flexible_track"]["contact_separations"],
            "zero_contact_samples": zero, "newton/step": s["newton_iterations"] / steps,
            "jacobian/step": s["jacobian_updates"] / steps, "retried": s.get("retried_steps"),
            "halved": s.get("halved_steps"), "cpu [s]": cpu,
            "rtf_cpu": cpu / max(res.simulated_time, 1e-12)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="detailed", choices=["simple", "detailed"])
    ap.add_argument("--distance", type=float, default=290.0)
    ap.add_argument("--dt", type=float, default=2e-4)
    ap.add_argument("--speed", type=float, default=40.0, help="km/h")
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.5, 0.55])
    a = ap.parse_args(argv)
    for g in a.gammas:
        r = run_once(a.variant, g, a.distance, a.dt, a.speed)
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()),
              flush=True)


if __name__ == "__main__":
    main()
