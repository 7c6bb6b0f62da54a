"""Unit tests of vtihomolog.definitions.campaign: matrix expansion, run ids, file errors."""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import vtihomolog
from vtihomolog.definitions.campaign import (CRUISE_DEFAULTS, CruiseSettings, RunCase,
                                             RunSettings, SpeedMode, canonical_json,
                                             inputs_id, load_campaign)
from vtihomolog.definitions.vehicle_loader import vehicle_path
from vtihomolog.errors import DefinitionError, UnitError
from vtihomolog.track.track_loader import track_path

BASE = {
    "name": "demo",
    "standard": "EN 14363:2005",
    "vehicles": [{"vehicle": "lrv_magalhaes2016", "variants": ["simple", "detailed"]}],
    "tracks": ["curve_r300", "tangent_500m"],
    "speeds": [40, 50, "cruise"],
    "seeds": [1, 2],
    "cruise": {"max_speed": 60, "acceleration": "0.6 m/s^2"},
}


def write(tmp_path: Path, doc: dict, name: str = "campaign.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def load(tmp_path, **changes):
    doc = {**BASE, **changes}
    doc = {k: v for k, v in doc.items() if v is not None}
    return load_campaign(write(tmp_path, doc))


# ---------------------------------------------------------------------------------------
# matrix expansion
# ---------------------------------------------------------------------------------------
def test_cartesian_product_counts_and_order(tmp_path):
    c = load(tmp_path)
    # 1 vehicle x 2 variants x 2 tracks x 3 speeds x 2 seeds
    assert len(c.cases) == 24
    first = c.cases[:6]
    assert [(k.variant, k.track, k.speed_label, k.seed) for k in first] == [
        ("simple", "curve_r300", "40 km/h", 1), ("simple", "curve_r300", "40 km/h", 2),
        ("simple", "curve_r300", "50 km/h", 1), ("simple", "curve_r300", "50 km/h", 2),
        ("simple", "curve_r300", "cruise", 1), ("simple", "curve_r300", "cruise", 2)]
    assert {k.track for k in c.cases} == {"curve_r300", "tangent_500m"}
    assert len({k.id for k in c.cases}) == 24


def test_cruise_entries_carry_settings_and_no_speed(tmp_path):
    c = load(tmp_path)
    cruise = [k for k in c.cases if k.speed_mode is SpeedMode.CRUISE]
    const = [k for k in c.cases if k.speed_mode is SpeedMode.CONSTANT]
    assert len(cruise) == 8 and len(const) == 16
    for k in cruise:
        assert k.speed is None and k.speed_kmh is None
        assert k.cruise.max_speed == pytest.approx(60 / 3.6, rel=1e-15)
        assert k.cruise.acceleration == 0.6
        # not written in the file: the default, recorded as an unconfirmed assumption
        assert k.cruise.deceleration == CRUISE_DEFAULTS["deceleration"][0]
    assert {k.speed for k in const} == {40 / 3.6, 50 / 3.6}
    assert all(k.cruise is None for k in const)
    keys = {a.key_path for a in c.assumptions}
    assert keys == {"cruise.deceleration", "cruise.min_speed"}
    assert all(a.unconfirmed for a in c.assumptions)


def test_exclusions(tmp_path):
    c = load(tmp_path, exclude=[{"variant": "detailed", "speed": 50}])
    assert len(c.cases) == 24 - 4
    assert not any(k.variant == "detailed" and k.speed_kmh == pytest.approx(50)
                   for k in c.cases)
    c = load(tmp_path, exclude=[{"speed": "cruise"}, {"track": "tangent_500m", "seed": 2}])
    assert len(c.cases) == 24 - 8 - 4  # 16 constant-speed, minus tangent seed 2 (2 x 2)
    assert all(k.speed_mode is SpeedMode.CONSTANT for k in c.cases)
    assert not any(k.track == "tangent_500m" and k.seed == 2 for k in c.cases)


def test_exclusion_matching_nothing_is_an_error(tmp_path):
    with pytest.raises(DefinitionError) as e:
        load(tmp_path, exclude=[{"speed": 70}])
    assert e.value.key_path == "exclude[0]"


def test_exclusion_with_unknown_name_suggests_the_closest(tmp_path):
    with pytest.raises(DefinitionError) as e:
        load(tmp_path, exclude=[{"variant": "detialed"}])
    assert e.value.key_path == "exclude[0].variant" and e.value.suggestion == "detailed"


def test_everything_excluded_is_an_error(tmp_path):
    with pytest.raises(DefinitionError, match="empty"):
        load(tmp_path, exclude=[{"vehicle": "lrv_magalhaes2016"}])


def test_variants_default_to_all_of_the_file_and_speeds_take_units(tmp_path):
    c = load(tmp_path, vehicles=["lrv_magalhaes2016"], speeds=["12 m/s", 36], seeds=None,
             tracks=["tangent_500m"], cruise=None)
    assert [(k.variant, k.speed, k.seed) for k in c.cases] == [
        ("simple", 12.0, None), ("simple", 10.0, None),
        ("detailed", 12.0, None), ("detailed", 10.0, None)]
    c = load(tmp_path, units={"velocity": "m/s"}, speeds=[10], variants=["detailed"],
             vehicles=["lrv_magalhaes2016"], cruise=None)
    assert {(k.variant, k.speed) for k in c.cases} == {("detailed", 10.0)}


def test_vehicle_given_as_path_relative_to_the_file(tmp_path):
    sub = tmp_path / "defs"
    sub.mkdir()
    shutil.copy(vehicle_path("lrv_magalhaes2016"), sub / "lrv_magalhaes2016.yaml")
    by_path = load(tmp_path, vehicles=[{"vehicle": "defs/lrv_magalhaes2016.yaml",
                                        "variants": ["simple", "detailed"]}])
    by_name = load(tmp_path)
    assert Path(by_path.cases[0].vehicle_file).parent == sub.resolve()
    # same content, same name: the folder does not enter the id
    assert [k.id for k in by_path.cases] == [k.id for k in by_name.cases]


def test_output_folder_is_relative_to_the_file_and_can_be_overridden(tmp_path):
    c = load(tmp_path, output="results/here")
    assert c.output == str((tmp_path / "results" / "here").resolve())
    c2 = load_campaign(write(tmp_path, BASE), output=tmp_path / "elsewhere")
    assert c2.output == str((tmp_path / "elsewhere").resolve())
    assert [k.id for k in c2.cases] == [k.id for k in c.cases]


def test_run_settings_and_options(tmp_path):
    c = load(tmp_path, run={"distance": "0.3 km", "duration": 20, "time_step": "0.1 ms",
                            "output_rate": 500, "options": {"b": 1, "a": "x"}})
    s = c.cases[0].settings
    assert (s.distance, s.duration, s.time_step, s.output_rate) == (300.0, 20.0,
                                                                  pytest.approx(1e-4), 500.0)
    assert s.options == (("a", "x"), ("b", 1))


@pytest.mark.parametrize("run, message", [
    # 5 ms / 0.3 ms = 16.7 steps per 200 Hz sample (the default rate)
    ({"time_step": 3e-4}, "16.67 time steps"),
    # 2 ms / 0.3 ms = 6.67 steps per 500 Hz sample
    ({"time_step": "0.3 ms", "output_rate": 500}, "6.667 time steps"),
])
def test_time_step_that_does_not_divide_the_output_period_is_refused(tmp_path, run, message):
    path = write(tmp_path, {**BASE, "run": run})
    with pytest.raises(DefinitionError, match=message) as e:
        load_campaign(path)
    assert e.value.file == str(path.resolve())
    assert e.value.key_path == "run.time_step"
    # 2.5e-4 s divides 5 ms and 2 ms
    ok = load(tmp_path, run={**run, "time_step": 2.5e-4})
    assert ok.cases[0].settings.time_step == pytest.approx(2.5e-4)


# ---------------------------------------------------------------------------------------
# run ids
# ---------------------------------------------------------------------------------------
def test_canonical_json_rules():
    """Sorted keys at every level, no spaces, repr floats, -0.0 as 0.0, tuples as lists."""
    a = {"b": 0.1, "a": {"y": (1, 2.5e-300), "x": -0.0}, "c": SpeedMode.CRUISE, "d": None}
    assert canonical_json(a) == ('{"a":{"x":0.0,"y":[1,2.5e-300]},"b":0.1,"c":"cruise",'
                                 '"d":null}')
    reordered = {"d": None, "c": SpeedMode.CRUISE, "a": {"x": 0.0, "y": [1, 2.5e-300]}, "b": 0.1}
    assert canonical_json(reordered) == canonical_json(a)
    # the id is the SHA-256 of exactly that text
    expected = hashlib.sha256(b'{"a":{"x":0.0,"y":[1,2.5e-300]},"b":0.1,"c":"cruise","d":null}')
    assert inputs_id(a) == expected.hexdigest()[:16]
    for bad in (math.nan, math.inf):
        with pytest.raises(DefinitionError):
            canonical_json({"x": bad})
    with pytest.raises(DefinitionError):
        canonical_json({"x": object()})


def test_ids_do_not_depend_on_key_order_in_the_file(tmp_path):
    doc = {**BASE, "run": {"time_step": 1e-4, "distance": 200, "options": {"p": 1, "q": 2}}}
    reordered = {k: doc[k] for k in reversed(list(doc))}
    reordered["cruise"] = {k: doc["cruise"][k] for k in reversed(list(doc["cruise"]))}
    reordered["run"] = {"options": {"q": 2, "p": 1}, "distance": 200, "time_step": 1e-4}
    a = load_campaign(write(tmp_path, doc, "a.yaml"))
    b = load_campaign(write(tmp_path, reordered, "b.yaml"))
    assert [k.id for k in a.cases] == [k.id for k in b.cases]


def test_ids_are_stable_across_processes(tmp_path):
    """Same ids in a fresh interpreter with another hash seed (no dependence on hash())."""
    path = write(tmp_path, BASE)
    here = [k.id for k in load_campaign(path).cases]
    code = ("import json,sys; from vtihomolog.definitions.campaign import load_campaign; "
            "print(json.dumps([k.id for k in load_campaign(sys.argv[1]).cases]))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                         text=True, env=env, check=True)
    assert json.loads(out.stdout) == here


def _case(**kw):
    args = dict(vehicle="lrv_magalhaes2016", variant="simple", track="curve_r300",
                speed=40 / 3.6)
    args.update(kw)
    return RunCase.create(**args)


def test_id_is_sensitive_to_every_input(tmp_path, monkeypatch):
    base = _case()
    vcopy = tmp_path / "lrv_magalhaes2016.yaml"
    vcopy.write_text(vehicle_path("lrv_magalhaes2016").read_text() + "\n# edited\n")
    tcopy = tmp_path / "curve_r300.yaml"
    tcopy.write_text(track_path("curve_r300").read_text().replace("cant: 100", "cant: 101"))
    from vtihomolog.track.flexible.loader import structure_path
    scopy = tmp_path / "rigid.yaml"
    scopy.write_text(structure_path("rigid").read_text() + "\n# edited\n")
    assert _case(structure=scopy).structure == "rigid"
    variants = {
        "vehicle content": _case(vehicle=vcopy),
        "structure content": _case(structure=scopy),
        "variant": _case(variant="detailed"),
        "track content": _case(track=tcopy),
        "track": _case(track="tangent_500m"),
        "structure": _case(structure="rigid"),
        "speed": _case(speed=40 / 3.6 + 1e-9),
        "cruise": _case(speed=None),
        "seed": _case(seed=1),
        "standard": _case(standard="EN 14363:2016"),
        "distance": _case(settings=RunSettings(distance=100.0)),
        "duration": _case(settings=RunSettings(duration=10.0)),
        "time_step": _case(settings=RunSettings(time_step=1e-4)),
        "output_rate": _case(settings=RunSettings(output_rate=200.0)),
        "options": _case(settings=RunSettings(options=(("solver", "x"),))),
    }
    ids = {name: c.id for name, c in variants.items()}
    assert base.id not in ids.values(), [n for n, i in ids.items() if i == base.id]
    assert len(set(ids.values())) == len(ids)
    cruise = _case(speed=None)
    for field, value in (("acceleration", 0.7), ("deceleration", 0.7), ("min_speed", 3.0),
                         ("max_speed", 15.0), ("allowed_noncompensated", 0.1),
                         ("spacing", 0.5)):
        other = _case(speed=None, cruise=CruiseSettings(**{field: value}))
        assert other.id != cruise.id, field
    assert _case().id == base.id  # and deterministic
    monkeypatch.setattr(vtihomolog, "__version__", "99.0.0")
    assert _case().id != base.id
    monkeypatch.undo()
    # the package's sources: other code, another run (session 4: the physics changed, the
    # version did not)
    import vtihomolog.definitions.campaign as dc
    assert dc.code_fingerprint() == dc.code_fingerprint()
    assert _case().id == base.id
    monkeypatch.setattr(dc, "_CODE_FINGERPRINT", "0" * 64)
    assert _case().id != base.id


def test_code_fingerprint_is_the_digest_of_the_package_sources():
    import vtihomolog.definitions.campaign as dc
    root = Path(vtihomolog.__file__).resolve().parent
    digest = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        digest.update(f.relative_to(root).as_posix().encode("utf-8"))
        digest.update(f.read_bytes())
    assert dc.code_fingerprint() == digest.hexdigest()


def test_id_ignores_the_folder_of_the_files(tmp_path):
    copy = tmp_path / "curve_r300.yaml"
    shutil.copy(track_path("curve_r300"), copy)
    assert _case(track=copy).id == _case().id
    assert _case(track=copy).track_file == str(copy.resolve())


def test_run_case_checks_its_arguments():
    with pytest.raises(DefinitionError) as e:
        _case(variant="simpel")
    assert e.value.suggestion == "simple"
    base = _case()
    with pytest.raises(DefinitionError):
        RunCase(**{**{f: getattr(base, f) for f in ("vehicle", "variant", "track", "structure",
                                                     "seed", "standard", "settings", "files")},
                   "speed_mode": SpeedMode.CONSTANT, "speed": -1.0, "cruise": None})
    with pytest.raises(DefinitionError):
        RunCase(**{**{f: getattr(base, f) for f in ("vehicle", "variant", "track", "structure",
                                                     "seed", "standard", "settings", "files")},
                   "speed_mode": SpeedMode.CRUISE, "speed": None, "cruise": None})


def test_duplicate_runs_are_refused(tmp_path):
    with pytest.raises(DefinitionError, match="twice"):
        load(tmp_path, speeds=[40, "40 km/h"])
    with pytest.raises(DefinitionError, match="identical inputs"):
        load(tmp_path, tracks=["curve_r300", str(track_path("curve_r300"))])


# ---------------------------------------------------------------------------------------
# file errors
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("change, key_path, suggestion", [
    ({"vehicels": BASE["vehicles"]}, "vehicels", "vehicles"),
    ({"cruise": {"acceleraton": 0.5, "max_speed": 60}}, "cruise.acceleraton", "acceleration"),
    ({"vehicles": [{"vehicle": "lrv_magalhaes2016", "varaints": ["simple"]}]},
     "vehicles[0].varaints", "variants"),
    ({"tracks": [{"track": "curve_r300", "structure": "rigid"}]}, "tracks[0].structure",
     "structures"),
    ({"run": {"time_stp": 1e-4}}, "run.time_stp", "time_step"),
    ({"exclude": [{"sped": 40}]}, "exclude[0].sped", "speed"),
])
def test_misspelt_keys_name_file_path_and_closest_key(tmp_path, change, key_path, suggestion):
    doc = {**BASE, **change}
    if "vehicels" in change:
        del doc["vehicles"]
    path = write(tmp_path, doc)
    with pytest.raises(DefinitionError) as e:
        load_campaign(path)
    assert e.value.file == str(path.resolve())
    assert e.value.key_path == key_path
    assert e.value.suggestion == suggestion
    assert f"did you mean '{suggestion}'" in str(e.value)


@pytest.mark.parametrize("change, key_path, suggestion", [
    ({"vehicles": ["lrv_magalhaes216"]}, "vehicles[0]", "lrv_magalhaes2016"),
    ({"variants": ["simpel"], "vehicles": ["lrv_magalhaes2016"]}, "variants", "simple"),
    ({"tracks": ["curve_r30"]}, "tracks[0]", "curve_r300"),
    ({"structures": ["rigd"]}, "structures", "rigid"),
    ({"speeds": [40, "crusie"]}, "speeds[1]", "cruise"),
    ({"standard": "EN14363:2005"}, "standard", "EN 14363:2005"),
])
def test_unknown_names_suggest_the_closest(tmp_path, change, key_path, suggestion):
    with pytest.raises(DefinitionError) as e:
        load(tmp_path, **change)
    assert e.value.key_path == key_path
    assert e.value.suggestion == suggestion


def test_missing_required_keys_and_bad_values(tmp_path):
    doc = dict(BASE)
    del doc["speeds"]
    with pytest.raises(DefinitionError, match="missing required key 'speeds'"):
        load_campaign(write(tmp_path, doc))
    with pytest.raises(DefinitionError) as e:
        load(tmp_path, speeds=[40, -5])
    assert e.value.key_path == "speeds[1]"
    with pytest.raises(UnitError):
        load(tmp_path, speeds=["40 kg"])
    with pytest.raises(DefinitionError) as e:
        load(tmp_path, seeds=[1, -1])
    assert e.value.key_path == "seeds[1]"
    with pytest.raises(DefinitionError):
        load(tmp_path, cruise={"acceleration": 0, "max_speed": 60})


def test_cruise_on_a_track_without_limits_needs_max_speed(tmp_path):
    with pytest.raises(DefinitionError, match="max_speed"):
        load(tmp_path, cruise={"acceleration": 0.5})
    c = load(tmp_path, speeds=[40], cruise={"acceleration": 0.5})  # no cruise: not needed
    assert all(k.cruise is None for k in c.cases)


def test_run_case_loads_its_definitions_with_seed_and_structure_applied(tmp_path):
    c = load(tmp_path, tracks=[{"track": "curve_r300", "structures": ["rigid"]}], speeds=[40],
             seeds=[7], variants=["detailed"],
             vehicles=["lrv_magalhaes2016"])
    (case,) = c.cases
    track = case.load_track()
    assert track.irregularities.seed == 7
    assert Path(track.structure).name == "rigid.yaml" and case.structure == "rigid"
    assert case.load_structure() is not None
    assert case.load_vehicle().name
    assert _case().load_track().structure == "" and _case().load_structure() is None
