"""Side-by-side trend measures of the R 150 m section runs on slab and on rigid track.

Usage (after both section campaigns have run and their outputs were kept under the names
below)::

    python reports/magalhaes2016/section_summary.py

Reads ``trends_slab_r150.json`` and ``trends_rigid_r150.json`` (the ``trends.json`` written by
``run_study.py --campaign campaign_<kind>_r150.yaml``) and prints the markdown table of the
README section "The R 150 m curve section on slab and rigid track".
"""
from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPEEDS = ("40 km/h", "50 km/h", "60 km/h", "cruise")


def _cv_row(t):
    p = t["cv"]["pairs"]["detailed"]
    return (f"{100 * p['fraction_below']:.0f} % of {p['cells']} cells; mean {p['mean_reference']:.1f} % (S)"
            f" vs {p['mean_variant']:.1f} % (D)")


def _speed_row(t, variant):
    v = t["cv"]["variants"][variant]
    means = " / ".join(f"{v['mean_by_speed'][s]:.1f}" for s in SPEEDS)
    grows = "grows" if v["increasing_with_speed"] else f"peak at {v['peak_speed']}"
    cc = "CC lowest" if v["cruise_lowest"] else "CC not lowest"
    return f"{means} % ({grows}; {cc})"


def _loss_row(t, variant):
    c = t["contact_loss"][variant]
    lengths = " / ".join(f"{c['length_by_speed'][s]:.2f}" for s in SPEEDS)
    return f"{lengths} m" + (" (same place)" if c["same_place"] else "")


def table(slab: dict, rigid: dict) -> str:
    rows = [("Detailed-model CVs below the simple model's", _cv_row(slab["ours"]), _cv_row(rigid["ours"])),
            ("Mean CV, detailed, 40 / 50 / 60 / CC", _speed_row(slab["ours"], "detailed"),
             _speed_row(rigid["ours"], "detailed")),
            ("Mean CV, simple, 40 / 50 / 60 / CC", _speed_row(slab["ours"], "simple"),
             _speed_row(rigid["ours"], "simple")),
            ("Longest contact loss, detailed", _loss_row(slab["ours"], "detailed"),
             _loss_row(rigid["ours"], "detailed")),
            ("Longest contact loss, simple", _loss_row(slab["ours"], "simple"),
             _loss_row(rigid["ours"], "simple"))]
    out = ["| trend (R 150 m section, s = 1300-1720 m) | CRTS II slab | rigid track |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(out)


def main():
    slab = json.loads((HERE / "trends_slab_r150.json").read_text())
    rigid = json.loads((HERE / "trends_rigid_r150.json").read_text())
    print(table(slab, rigid))


if __name__ == "__main__":
    main()
