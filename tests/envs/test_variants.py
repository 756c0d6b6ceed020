"""envs.variants: deterministic, bounded building variants that build and simulate."""

from __future__ import annotations

import numpy as np
import pytest

from envs import FiveZoneEnv, load_building
from envs.building import DEFAULT_BUILDING
from envs.calibrate import PARAMETERS
from envs.variants import (
    _CALIBRATION_TABLE,
    VARIED_PARAMETERS,
    building_variant,
    variant_calibration,
)


def test_deterministic_and_cached(tmp_path) -> None:
    first = building_variant(3, directory=tmp_path / "a")
    again = building_variant(3, directory=tmp_path / "a")
    elsewhere = building_variant(3, directory=tmp_path / "b")
    assert first == again and first.name == elsewhere.name
    assert first.read_text() == elsewhere.read_text()
    assert [p.name for p in (tmp_path / "a").iterdir()] == [first.name]  # no temp files left


def test_seeds_differ(tmp_path) -> None:
    paths = {building_variant(seed, directory=tmp_path) for seed in range(4)}
    assert len(paths) == 4
    tables = [load_building(p).calibration for p in paths]
    assert all(a != b for i, a in enumerate(tables) for b in tables[i + 1 :])


@pytest.mark.parametrize("spread", [0.1, 0.25, 3.0])
def test_within_bounds_and_spread(spread: float) -> None:
    base = load_building(DEFAULT_BUILDING).calibration
    for seed in range(10):
        table = variant_calibration(seed, spread)
        for name in VARIED_PARAMETERS:
            if name not in PARAMETERS:
                continue
            low, high = PARAMETERS[name]
            assert low <= table[name] <= high
            if name.endswith("_offset"):
                assert abs(table[name] - base.get(name, 0.0)) <= spread + 1e-12
            else:
                factor = table[name] / base.get(name, 1.0)
                clipped = table[name] in (low, high)
                assert clipped or 1 / (1 + spread) - 1e-12 <= factor <= 1 + spread + 1e-12
        for name in set(table) - set(VARIED_PARAMETERS):  # e.g. dx_high_speed_eir_scale
            assert table[name] == base[name]


def test_zero_spread_is_the_base_within_bounds() -> None:
    table = variant_calibration(5, spread=0.0)
    base = load_building().calibration
    assert all(
        table[name] == pytest.approx(np.clip(base.get(name, 1.0), *PARAMETERS[name]))
        for name in table
        if name in PARAMETERS and not name.endswith("_offset")
    )


def _uncalibrated(tmp_path, extra: str = ""):
    path = tmp_path / f"uncalibrated{len(extra)}.toml"
    path.write_text(_CALIBRATION_TABLE.sub("", DEFAULT_BUILDING.read_text()).rstrip("\n") + extra)
    return path


def test_scales_multiply_the_base_calibration(tmp_path) -> None:
    """A base file with a [calibration] table: the variant scales its values, table replaced."""
    base = _uncalibrated(
        tmp_path,
        "\n\n[calibration]  # fitted\nwall_ua_scale = 1.2\nmass_capacity_scale = 2.0"
        "\ncooling_load_scale = 1.7\nsupply_air_offset = -1.0\n",
    )
    plain = variant_calibration(8, base=_uncalibrated(tmp_path))
    path = building_variant(8, directory=tmp_path / "v", base=base)
    table = load_building(path).calibration
    headers = [line for line in path.read_text().splitlines() if line.startswith("[calibration]")]
    assert len(headers) == 1
    assert table["wall_ua_scale"] == pytest.approx(1.2 * plain["wall_ua_scale"])
    assert table["mass_capacity_scale"] == pytest.approx(2.0 * plain["mass_capacity_scale"])
    if "supply_air_offset" in PARAMETERS:
        assert table["supply_air_offset"] == pytest.approx(-1.0 + plain["supply_air_offset"])
    else:  # not a calibration parameter any more: kept as the base has it
        assert table["supply_air_offset"] == -1.0
    assert table["cooling_load_scale"] == 1.7


@pytest.mark.parametrize(("seed", "spread"), [(-1, 0.25), (1.5, 0.25), (0, -0.1), (0, np.nan)])
def test_bad_arguments(seed, spread) -> None:
    with pytest.raises(ValueError):
        variant_calibration(seed, spread)


def test_variant_builds_and_simulates(tmp_path) -> None:
    """A reference city on a variant: finite states, and a different building than the base."""
    runs = []
    for building in (building_variant(1, spread=0.5, directory=tmp_path), None):
        env = FiveZoneEnv(city="Chicago", building=building, period=("04-15", 1), warmup_days=1)
        obs, _ = env.reset(seed=0)
        setback = np.array([15.0] * 5 + [30.0] * 5, dtype=np.float32)
        temps, power = [], 0.0
        for _ in range(96):
            obs, _, _, _, info = env.step(setback)
            temps.append(env.layout.get(obs, "zone_temperature"))
            power += info["power_w"]
        runs.append((np.array(temps), power))
        assert np.all(np.isfinite(runs[-1][0])) and np.isfinite(power)
    assert not np.allclose(runs[0][0], runs[1][0], atol=0.05)
