"""envs.building: typed, read-only parameters with their defaults declared once.

A loaded building is cached and shared by every env, so no caller may change it in place; a
building file is checked at the door (unknown sections and keys, missing keys, wrong types);
modified buildings (calibration, variants, site sizing) are new buildings.
"""

from __future__ import annotations

import copy
import dataclasses
import pickle
import re
from pathlib import Path

import pytest

from envs.building import (
    DEFAULT_BUILDING,
    Building,
    Calibration,
    Constructions,
    Hvac,
    Model,
    Params,
    Plenum,
    Sizing,
    _load,
    load_building,
    params_from,
    replace_params,
)
from envs.calibrate import with_calibration
from envs.derive.derive_building import main as derive_building
from envs.frozen import FrozenMap
from envs.sizing import sized_for_site
from envs.variants import variant_building, variant_calibration

SECTIONS = ("constructions", "plenum", "hvac", "model", "sizing", "calibration")
CLASSES = {
    "constructions": Constructions,
    "plenum": Plenum,
    "hvac": Hvac,
    "model": Model,
    "sizing": Sizing,
    "calibration": Calibration,
}
EPJSON = DEFAULT_BUILDING.parent / "5ZoneAutoDXVAV.epJSON"
EIO = DEFAULT_BUILDING.parent / "energyplus_sizing" / "eplusout.eio"


def _fresh() -> Building:
    """The shipped building parsed again, bypassing the cache."""
    return _load.__wrapped__(DEFAULT_BUILDING.resolve())


def _mappings(b: Building) -> dict[str, object]:
    out: dict[str, object] = {s: getattr(b, s) for s in SECTIONS}
    out["schedules"] = b.schedules
    out["schedules.occupy_1.days[0]"] = b.schedules["occupy_1"].days[0]
    out.update({f"zones[{i}].interior_walls": z.interior_walls for i, z in enumerate(b.zones)})
    return out


def _edited(tmp_path: Path, edit, name: str = "edited.toml") -> Path:
    path = tmp_path / name
    path.write_text(edit(DEFAULT_BUILDING.read_text()))
    return path


def _add_to(section: str, line: str):
    """An edit that adds ``line`` right under the ``[section]`` header."""

    def edit(text: str) -> str:
        new, n = re.subn(
            rf"^(\[{re.escape(section)}\][^\n]*\n)", rf"\g<1>{line}\n", text, count=1, flags=re.M
        )
        assert n == 1, section
        return new

    return edit


# -- read-only ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name", [*SECTIONS, "schedules", "schedules.occupy_1.days[0]", "zones[0].interior_walls"]
)
def test_mutating_a_parameter_mapping_raises_type_error(name: str) -> None:
    building = load_building()
    mapping = _mappings(building)[name]
    key = next(iter(mapping))
    before = mapping[key]
    with pytest.raises(TypeError):
        mapping[key] = 0.0  # type: ignore[index]
    with pytest.raises(TypeError):
        mapping["new_key"] = 1.0  # type: ignore[index]
    with pytest.raises(TypeError):
        del mapping[key]  # type: ignore[attr-defined]
    assert not hasattr(mapping, "update") and not hasattr(mapping, "pop")
    assert mapping[key] == before
    assert (
        load_building() is building
        and _mappings(load_building())[name] == _mappings(_fresh())[name]
    )


@pytest.mark.parametrize("section", SECTIONS)
def test_fields_cannot_be_reassigned_and_lists_are_tuples(section: str) -> None:
    params = getattr(load_building(), section)
    name = next(iter(params))
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(params, name, 0.0)
    for key, value in params.items():
        assert not isinstance(value, list | dict), f"{section}.{key} is mutable: {value!r}"


def test_the_cached_building_is_unaffected_by_attempts_and_copies() -> None:
    building = load_building()
    for mapping in _mappings(building).values():
        try:
            mapping["solar_scale"] = 99.0  # type: ignore[index]
        except TypeError:
            pass
    changed = with_calibration(building, {"solar_scale": 99.0})
    assert changed.calibration["solar_scale"] == 99.0
    assert load_building() is building
    assert building == _fresh()
    assert building.calibration["solar_scale"] == _fresh().calibration["solar_scale"] != 99.0


def test_building_pickles_copies_and_converts() -> None:
    """Buildings cross process boundaries (pickle) and tools copy them (deepcopy, asdict)."""
    building = load_building()
    assert pickle.loads(pickle.dumps(building)) == building
    assert copy.deepcopy(building) == building
    as_dict = dataclasses.asdict(building)
    assert as_dict["calibration"]["solar_scale"] == building.calibration["solar_scale"]
    assert dict(building.hvac)["cooling_cop"] == building.hvac.cooling_cop
    assert hash(building.zones[0].interior_walls) == hash(
        FrozenMap(building.zones[0].interior_walls)
    )


def test_sections_read_as_mappings_and_typed_fields() -> None:
    b = load_building()
    assert b.hvac["cooling_cop"] == b.hvac.cooling_cop == 3.0
    assert b.calibration.get("solar_scale") == b.calibration.solar_scale
    assert {**b.sizing}["design_flow_m3s"] == b.sizing.design_flow_m3s
    assert isinstance(b.sizing["basin_heater_w"], float)  # 200 in the file, a float here
    with pytest.raises(KeyError):
        b.hvac["no_such_key"]


# -- defaults in one place ---------------------------------------------------------------------
def _defaults(cls: type[Params]) -> dict[str, object]:
    return {
        f.name: f.default for f in dataclasses.fields(cls) if f.default is not dataclasses.MISSING
    }


def test_every_default_is_present_after_load(tmp_path) -> None:
    """A file without any optional key loads with every key, each at its declared default."""
    optional = {name: set(_defaults(cls)) for name, cls in CLASSES.items()}

    def strip(text: str) -> str:
        text = re.sub(r"\n\[calibration\].*\Z", "\n", text, flags=re.S)
        for keys in optional.values():
            for key in keys:
                text = re.sub(rf"^{key} = [^\n]*\n", "", text, flags=re.M)
        return text

    b = load_building(_edited(tmp_path, strip, "minimal.toml"))
    for name, cls in CLASSES.items():
        params = getattr(b, name)
        assert list(params) == [f.name for f in dataclasses.fields(cls)], name
        for key, default in _defaults(cls).items():
            assert params[key] == default, f"{name}.{key}"
    assert b.calibration == Calibration()
    assert b.hvac["terminal_oa_schedule"] == 0.0 and b.hvac["condenser_type"] == "AirCooled"
    assert b.sizing["site"] == "" and b.sizing["air_density"] == pytest.approx(1.204)
    # ... and the shipped file's own values where it sets them
    shipped = load_building()
    assert shipped.hvac["terminal_oa_schedule"] == 0.005
    assert shipped.hvac["condenser_type"] == "EvaporativelyCooled"
    assert set(shipped.calibration) == set(Calibration.__dataclass_fields__)


def test_calibration_defaults_are_neutral() -> None:
    for name, value in _defaults(Calibration).items():
        assert value == (0.0 if name.endswith("_offset") else 1.0), name
    assert Calibration().changed() == {}
    assert load_building().calibration.changed()["solar_scale"] == 0.83178


# -- checked at the door -----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("section", "line", "message"),
    [
        ("hvac", "cooling_copp = 3.0", r"unknown key 'cooling_copp' in \[hvac\] of .*edited\.toml"),
        (
            "calibration",
            "solar_scael = 1.1",
            r"unknown key 'solar_scael' in \[calibration\] of .*edited\.toml",
        ),
        ("sizing", "sitee = 'x'", r"unknown key 'sitee' in \[sizing\]"),
        ("model", "fan_allways_on = true", r"unknown key 'fan_allways_on' in \[model\]"),
        ("plenum", "volumee = 1.0", r"unknown key 'volumee' in \[plenum\]"),
        ("constructions", "r_si = 0.1", r"unknown key 'r_si' in \[constructions\]"),
        ("meta", "holiday = []", r"unknown key 'holiday' in \[meta\]"),
        ("ground", "monthly = []", r"unknown key 'monthly' in \[ground\]"),
        ("schedules", "activity = 1.0", r"unknown key 'activity' in \[schedules\]"),
        ("[zones]", "peeople = 3", r"unknown key 'peeople' in \[zones\[0\]\]"),
    ],
)
def test_an_unknown_key_is_refused_with_its_name_section_and_file(
    tmp_path, section: str, line: str, message: str
) -> None:
    path = _edited(tmp_path, _add_to(section, line))
    with pytest.raises(ValueError, match=message) as err:
        load_building(path)
    assert "\n" not in str(err.value)


def test_an_unknown_section_is_refused(tmp_path) -> None:
    path = _edited(tmp_path, lambda t: t + "\n[calibraton]\nsolar_scale = 1.0\n")
    with pytest.raises(ValueError, match=r"unknown section \[calibraton\] in .*edited\.toml"):
        load_building(path)


def test_a_missing_required_key_is_refused(tmp_path) -> None:
    path = _edited(tmp_path, lambda t: re.sub(r"^cooling_cop = [^\n]*\n", "", t, flags=re.M))
    with pytest.raises(ValueError, match=r"\[hvac\] of .*edited\.toml lacks cooling_cop"):
        load_building(path)
    path = _edited(tmp_path, lambda t: t.replace("[sizing]", "[sizing_old]"), "nosizing.toml")
    with pytest.raises(ValueError, match=r"lacks the \[sizing\] section"):
        load_building(path)


@pytest.mark.parametrize(
    ("pattern", "replacement", "message"),
    [
        (r"^cooling_cop = [^\n]*$", 'cooling_cop = "three"', r"cooling_cop in \[hvac\] .* float"),
        (r"^fan_always_on = [^\n]*$", "fan_always_on = 1", r"fan_always_on in \[model\] .* bool"),
        (r"^cooling_plf = [^\n]*$", "cooling_plf = 0.85", r"cooling_plf in \[hvac\] .* list"),
        (r"^wall_ua_scale = [^\n]*$", "wall_ua_scale = true", r"wall_ua_scale in \[calibration\]"),
    ],
)
def test_a_value_of_the_wrong_type_is_refused(tmp_path, pattern, replacement, message) -> None:
    path = _edited(tmp_path, lambda t: re.sub(pattern, replacement, t, count=1, flags=re.M))
    with pytest.raises(TypeError, match=message):
        load_building(path)


def test_replace_params_validates_and_keeps_the_original() -> None:
    cal = load_building().calibration
    new = replace_params(cal, {"solar_scale": 1.5})
    assert new.solar_scale == 1.5 and cal.solar_scale == 0.83178
    with pytest.raises(ValueError, match="unknown key 'solar' in \\[calibration\\]"):
        replace_params(cal, {"solar": 1.5})
    with pytest.raises(TypeError, match="solar_scale"):
        replace_params(cal, {"solar_scale": "1.5"})
    with pytest.raises(ValueError, match="unknown key 'x' in \\[hvac\\] of here"):
        params_from(Hvac, {**load_building().hvac, "x": 1.0}, "hvac", "here")


# -- modified buildings are new buildings ------------------------------------------------------
def test_calibration_builds_a_new_building() -> None:
    base = load_building()
    uncalibrated = with_calibration(base, {})
    assert uncalibrated.calibration == Calibration()
    assert base.calibration == _fresh().calibration and base.calibration.changed()
    with pytest.raises(ValueError, match="unknown key 'solar' in \\[calibration\\]"):
        with_calibration(base, {"solar": 1.0})


def test_variants_do_not_change_the_base() -> None:
    base = load_building()
    table = variant_calibration(3)
    variant = variant_building(3)
    assert set(table) == set(Calibration.__dataclass_fields__)
    assert dict(variant.calibration) == table != dict(base.calibration)
    assert variant.hvac is base.hvac and variant.zones is base.zones  # only the calibration
    assert load_building() is base and base == _fresh()


def test_site_sizing_does_not_change_the_base() -> None:
    base = load_building()
    sited = sized_for_site(base, "Tucson", 809.0)
    assert sited.sizing["site"] == "Tucson" and base.sizing["site"] == ""
    assert sited.sizing["zone_max_flow_m3s"] != base.sizing["zone_max_flow_m3s"]
    assert load_building() is base and base == _fresh()


def test_the_derived_building_file_loads_unchanged(tmp_path) -> None:
    """``envs.derive.derive_building`` writes a file that loads to the shipped building (the
    shipped file adds only the fitted ``[calibration]``)."""
    out = tmp_path / "derived.toml"
    derive_building([str(EPJSON), "--eio", str(EIO), "--out", str(out)])
    derived = load_building(out)
    shipped = load_building()
    assert derived.calibration == Calibration()
    assert dataclasses.replace(derived, calibration=shipped.calibration) == shipped
