"""The world fingerprint: stable, and changed by every world-defining file and version."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import envs
import envs.fingerprint as fp
from envs.building import DEFAULT_BUILDING
from envs.sizing import SITE_SIZING

ROOT = Path(__file__).resolve().parents[2]


def _edit(src: Path, dst: Path, pattern: str, repl: str) -> Path:
    text = src.read_text()
    new, n = re.subn(pattern, repl, text, count=1, flags=re.MULTILINE)
    assert n == 1, f"{pattern!r} not found in {src}"
    dst.write_text(new)
    return dst


def test_printable_form_and_digest() -> None:
    world = envs.world_fingerprint("Pittsburgh")
    assert re.fullmatch(r"[0-9a-f]{64}", world.digest)
    assert str(world) == world.label == f"world v{fp.WORLD_VERSION} · {world.digest[:8]}"
    assert world.to_dict()["digest"] == world.digest
    assert world.world_version == fp.WORLD_VERSION and world.kernel_version == fp.KERNEL_VERSION


def test_stable_across_calls_city_spellings_and_processes() -> None:
    world = envs.world_fingerprint("NewYork")
    assert envs.world_fingerprint("NewYork") == world
    assert envs.world_fingerprint("new york") == world
    run = subprocess.run(
        [sys.executable, "-c", "import envs; print(envs.world_fingerprint('NewYork').digest)"],
        cwd=ROOT,
        env={**os.environ, "PYTHONHASHSEED": "123"},
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert run.stdout.strip() == world.digest


def test_each_city_is_its_own_world_sharing_building_and_sizing() -> None:
    worlds = [envs.world_fingerprint(c) for c in ("Pittsburgh", "Tucson", "NewYork")]
    assert len({w.digest for w in worlds}) == 3
    assert len({(w.building_sha256, w.sizing_sha256) for w in worlds}) == 1


def test_a_copy_of_the_building_is_the_same_world(tmp_path: Path) -> None:
    copy = tmp_path / "copy.toml"
    shutil.copyfile(DEFAULT_BUILDING, copy)
    assert envs.world_fingerprint("Tucson", building=copy) == envs.world_fingerprint("Tucson")


def test_building_file_and_calibration_change_the_world(tmp_path: Path) -> None:
    base = envs.world_fingerprint("Tucson")
    zone = _edit(DEFAULT_BUILDING, tmp_path / "a.toml", r"^year = (\d+)", r"year = 1\1")
    calib = _edit(
        DEFAULT_BUILDING,
        tmp_path / "b.toml",
        r"^air_capacity_scale = ([0-9.]+)",
        r"air_capacity_scale = \g<1>1",
    )
    digests = {base.digest}
    for path in (zone, calib):
        world = envs.world_fingerprint("Tucson", building=path)
        assert world.building_sha256 != base.building_sha256
        assert world.weather_sha256 == base.weather_sha256
        digests.add(world.digest)
    assert len(digests) == 3


def test_sizing_table_changes_the_world(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    base = envs.world_fingerprint("Pittsburgh")
    sizing = tmp_path / "site_sizing.toml"
    sizing.write_text(SITE_SIZING.read_text() + "\n# one more line\n")
    monkeypatch.setattr(fp, "SITE_SIZING", sizing)
    world = envs.world_fingerprint("Pittsburgh")
    assert world.sizing_sha256 != base.sizing_sha256 and world.digest != base.digest


def test_weather_changes_the_world(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    base = envs.world_fingerprint("Pittsburgh")
    shipped = fp.DATA_DIR / "Pittsburgh.npz"
    data = tmp_path / "weather"
    data.mkdir()
    raw = shipped.read_bytes()
    (data / "Pittsburgh.npz").write_bytes(raw[:-1] + bytes([raw[-1] ^ 1]))  # one bit flipped
    monkeypatch.setattr(fp, "DATA_DIR", data)
    assert envs.world_fingerprint("Pittsburgh").weather_sha256 != base.weather_sha256
    epw = tmp_path / "site.epw"
    epw.write_text("LOCATION,Somewhere\n")
    one = envs.world_fingerprint(weather=epw)
    assert one.weather_sha256 != base.weather_sha256
    epw.write_text("LOCATION,Somewhere else\n")  # rewritten: hashed again
    assert envs.world_fingerprint(weather=epw).digest != one.digest


@pytest.mark.parametrize("name", ["WORLD_VERSION", "KERNEL_VERSION"])
def test_versions_change_the_world(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    base = envs.world_fingerprint("Pittsburgh")
    monkeypatch.setattr(fp, name, getattr(fp, name) + 1)
    bumped = envs.world_fingerprint("Pittsburgh")
    assert bumped.digest != base.digest
    assert bumped.weather_sha256 == base.weather_sha256


def test_env_carries_its_world(tmp_path: Path) -> None:
    env = envs.FiveZoneEnv("Tucson", period="jan")
    assert env.world == envs.world_fingerprint("Tucson")
    copy = tmp_path / "b.toml"
    shutil.copyfile(DEFAULT_BUILDING, copy)
    assert envs.FiveZoneEnv("Tucson", period="jan", building=copy).world == env.world


def test_bad_inputs_name_the_problem(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown city 'Atlantis'; valid keys: "):
        envs.world_fingerprint("Atlantis")
    with pytest.raises(TypeError, match="city must be a city key string, got int"):
        envs.world_fingerprint(3)  # type: ignore[arg-type]
    with pytest.raises(FileNotFoundError, match="building file .*nope.toml not found"):
        envs.world_fingerprint(building=tmp_path / "nope.toml")
    with pytest.raises(FileNotFoundError, match="weather file .*nope.epw not found"):
        envs.world_fingerprint(weather=tmp_path / "nope.epw")


def test_warn_if_other_world() -> None:
    world = envs.world_fingerprint("Pittsburgh")
    other = envs.world_fingerprint("Tucson")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert fp.warn_if_other_world(world.to_dict(), world, "file x", "fix it")
        assert not fp.warn_if_other_world(None, world, "file x", "fix it", missing_ok=True)
    with pytest.warns(fp.WorldMismatchWarning, match=f"file x was made in {other.label}.*fix it"):
        fp.warn_if_other_world(other.to_dict(), world, "file x", "fix it")
    with pytest.warns(fp.WorldMismatchWarning, match="records no world fingerprint"):
        fp.warn_if_other_world(None, world, "file x", "fix it")
