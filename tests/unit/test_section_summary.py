"""The side-by-side table of the seed-003 section runs (reports/magalhaes2016/section_summary.py)
prints the trend measures it is given (here the committed rigid-track study twice)."""
from __future__ import annotations

import importlib.util
import json

from conftest import REPO_ROOT

HERE = REPO_ROOT / "reports" / "magalhaes2016"


def test_table_shows_the_trend_measures():
    spec = importlib.util.spec_from_file_location("section_summary", HERE / "section_summary.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    t = json.loads((HERE / "trends.json").read_text())
    text = mod.table(t, t)
    lines = text.splitlines()
    assert len(lines) == 7 and lines[0].count("|") == 4
    d = t["ours"]["cv"]["pairs"]["detailed"]
    assert f"{100 * d['fraction_below']:.0f} % of {d['cells']} cells" in text
    assert f"{t['ours']['cv']['variants']['simple']['mean_by_speed']['60 km/h']:.1f}" in text
