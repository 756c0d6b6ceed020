"""Tests of envs.weather: shipped cities, EPW reading, 15-minute steps, OU noise."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from envs import epw
from envs import weather as W
from envs.weather import (
    CITIES,
    REFERENCE_CITIES,
    TARGET_CITIES,
    HourlyWeather,
    load_city,
    ornstein_uhlenbeck,
    read_epw,
    to_steps,
)


def source_epw(key: str) -> Path:
    """The source EPW of a shipped city: the copy the package ships (envs/data/epw/)."""
    return W.city_epw(key)


def write_epw(path: Path, year: int = 1991, n_rows: int | None = None) -> HourlyWeather:
    """Write a synthetic EPW with smooth values; returns what read_epw should give."""
    start = pd.date_range(f"{year}-01-01", f"{year}-12-31 23:00", freq="h")
    t = np.arange(len(start), dtype=np.float64)
    dry = np.round(10 + 8 * np.sin(2 * np.pi * t / 24), 1)
    # Sunshine only in hours ending 09:00..16:00 (the sun is up then all year at 40°N).
    ending = start.hour.to_numpy() + 1
    day = (ending >= 9) & (ending <= 16)
    ghi = np.where(day, np.round(400 * np.sin(np.pi * (ending - 8.5) / 8)), 0.0)
    header = [
        "LOCATION,Testville,-,XXX,TEST,999999,40.00,-80.00,-5.0,300.0",
        "DESIGN CONDITIONS,0",
        "TYPICAL/EXTREME PERIODS,0",
        "GROUND TEMPERATURES,0",
        "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0",
        "COMMENTS 1,synthetic",
        "COMMENTS 2,",
        "DATA PERIODS,1,1,Data,Tuesday, 1/ 1,12/31",
    ]
    rows = [
        f"{year},{d.month},{d.day},{d.hour + 1},60,?,{dry[i]},5.0,70,100000,0,0,300,"
        f"{ghi[i]:.0f},{ghi[i] / 2:.0f},{ghi[i] / 2:.0f},0,0,0,0,180,3.5,5,5,20,7000,9,"
        "999999999,10,0.1,0,88,0.2,0,0"
        for i, d in enumerate(start)
    ]
    path.write_text("\n".join(header + rows[:n_rows]) + "\n")
    keep = ~((start.month == 2) & (start.day == 29))
    zeros = np.zeros(keep.sum())
    return HourlyWeather(
        location=W.Location(
            path.stem, "Testville, XXX", "999999", 40.0, -80.0, -5.0, 300.0, path.name
        ),
        dry_bulb=dry[keep],
        dew_point=zeros + 5,
        rel_humidity=zeros + 70,
        pressure=zeros + 1e5,
        wind_speed=zeros + 3.5,
        wind_direction=zeros + 180,
        ghi=ghi[keep],
        dni=np.round(ghi[keep] / 2),
        dhi=np.round(ghi[keep] / 2),
        horizontal_ir=zeros + 300,
    )


def assert_same(a: HourlyWeather, b: HourlyWeather) -> None:
    assert a.location == b.location
    for name in W.HOURLY_FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_city_lists() -> None:
    assert TARGET_CITIES == ("Pittsburgh", "Tucson", "NewYork")
    assert set(TARGET_CITIES).isdisjoint(REFERENCE_CITIES)
    assert CITIES == TARGET_CITIES + REFERENCE_CITIES and len(set(CITIES)) == 16


@pytest.mark.parametrize("key", CITIES)
def test_shipped_city_loads_without_pickle(key: str) -> None:
    path = W.DATA_DIR / f"{key}.npz"
    with np.load(path, allow_pickle=False) as npz:
        assert all(npz[name].dtype == np.float32 for name in W.HOURLY_FIELDS)
        assert str(npz["key"]) == key and len(str(npz["sha256"])) == 64
    w = load_city(key)
    assert w.location.key == key
    for name in W.HOURLY_FIELDS:
        arr = getattr(w, name)
        assert arr.shape == (8760,) and arr.dtype == np.float64 and np.isfinite(arr).all()
        assert not arr.flags.writeable
    assert (w.ghi >= 0).all() and (w.rel_humidity <= 100).all()


def test_locations() -> None:
    pit = load_city("Pittsburgh").location
    assert (pit.latitude, pit.longitude, pit.tz_hours, pit.wmo) == (40.35, -79.92, -5.0, "725205")
    assert load_city("Tucson").location.wmo == "722745"
    assert load_city("NewYork").location.wmo == "744860"
    assert load_city("Sydney").location.latitude < 0
    assert load_city("Granada").location.wmo == "084190"  # leading zero kept


def test_load_city_key_matching() -> None:
    assert load_city("newyork") is load_city("New York") is load_city("NewYork")
    assert load_city("port_angeles").location.key == "PortAngeles"
    with pytest.raises(KeyError, match="Pittsburgh, Tucson"):
        load_city("Atlantis")


@pytest.mark.parametrize("key", CITIES)
def test_shipped_matches_source_epw(key: str) -> None:
    src = source_epw(key)
    assert_same(load_city(key), read_epw(src))
    with np.load(W.DATA_DIR / f"{key}.npz", allow_pickle=False) as npz:
        assert str(npz["sha256"]) == hashlib.sha256(src.read_bytes()).hexdigest()


def test_read_epw_synthetic_and_leap_year(tmp_path: Path) -> None:
    expected = write_epw(tmp_path / "plain.epw")
    got = read_epw(tmp_path / "plain.epw")
    assert got.location.key == "plain"  # unknown WMO -> file stem
    assert_same(got, expected)
    leap = write_epw(tmp_path / "leap.epw", year=1996)  # 8784 rows
    got = read_epw(tmp_path / "leap.epw")
    np.testing.assert_array_equal(got.dry_bulb, leap.dry_bulb)
    np.testing.assert_array_equal(got.ghi, leap.ghi)


def test_read_epw_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.epw"
    with pytest.raises(FileNotFoundError) as info:
        read_epw(missing)
    assert str(missing) in str(info.value) and "envs.weather.CITIES" in str(info.value)


def test_read_epw_truncated_file(tmp_path: Path) -> None:
    write_epw(tmp_path / "short.epw", n_rows=100)
    with pytest.raises(ValueError, match=r"100 hourly rows.*expected 8760"):
        read_epw(tmp_path / "short.epw")


def test_read_epw_missing_values(tmp_path: Path) -> None:
    path = tmp_path / "gap.epw"
    write_epw(path)
    lines = path.read_text().splitlines()
    cells = lines[20].split(",")
    cells[6] = "99.9"  # dry bulb missing code
    lines[20] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"line 21, field dry_bulb .*missing-value code"):
        read_epw(path)


@pytest.fixture(scope="module")
def pittsburgh() -> tuple[HourlyWeather, W.StepWeather]:
    hourly = load_city("Pittsburgh")
    return hourly, to_steps(hourly)


def test_step_times(pittsburgh: tuple[HourlyWeather, W.StepWeather]) -> None:
    _, steps = pittsburgh
    assert steps.n_steps == 35_040 and steps.steps_per_hour == 4
    assert steps.times[0] == pd.Timestamp("1991-01-01 00:00") and steps.times.tz is None
    assert steps.times[0].day_of_week == 1  # Tuesday
    assert steps.times[-1] == pd.Timestamp("1991-12-31 23:45")
    assert steps.midpoints[0] == pd.Timestamp("1991-01-01 00:07:30")
    for name in W.STATE_FIELDS + W.RADIATION_FIELDS:
        assert getattr(steps, name).shape == (35_040,)


@pytest.mark.parametrize("name", W.RADIATION_FIELDS)
def test_radiation_energy_conserving(
    pittsburgh: tuple[HourlyWeather, W.StepWeather], name: str
) -> None:
    hourly, steps = pittsburgh
    epw, stepped = getattr(hourly, name), getattr(steps, name).reshape(8760, 4)
    np.testing.assert_allclose(stepped.mean(axis=1), epw, rtol=1e-6, atol=1e-9)
    assert (stepped >= 0).all()
    assert (stepped[epw == 0] == 0).all()
    assert (stepped.std(axis=1) > 0).any()  # really interpolated, not a step function


@pytest.mark.parametrize("name", W.STATE_FIELDS)
def test_state_interpolation(pittsburgh: tuple[HourlyWeather, W.StepWeather], name: str) -> None:
    hourly, steps = pittsburgh
    end = getattr(hourly, name)  # value at the end of each hour
    start = np.roll(end, 1)  # value at its start (periodic: Jan 1 00:00 = Dec 31 24:00)
    stepped = getattr(steps, name).reshape(8760, 4)
    np.testing.assert_allclose(stepped.mean(axis=1), (start + end) / 2, atol=1e-9)
    lo, hi = np.minimum(start, end)[:, None], np.maximum(start, end)[:, None]
    assert ((stepped >= lo - 1e-9) & (stepped <= hi + 1e-9)).all()
    # periodic continuity: the wrap from Dec 31 23:52:30 to Jan 1 00:07:30 is no bigger jump
    # than linear interpolation allows anywhere else
    flat = stepped.ravel()
    max_jump = np.abs(np.diff(np.r_[end[-1], end])).max() / 4
    assert abs(flat[0] - flat[-1]) <= max_jump + 1e-9
    assert np.abs(np.diff(flat)).max() <= max_jump + 1e-9


def test_to_steps_other_resolution(pittsburgh: tuple[HourlyWeather, W.StepWeather]) -> None:
    hourly, _ = pittsburgh
    hourly_steps = to_steps(hourly, steps_per_hour=1)
    np.testing.assert_allclose(hourly_steps.ghi, hourly.ghi)
    assert to_steps(hourly, 6).n_steps == 8760 * 6
    with pytest.raises(ValueError, match="divisor of 60"):
        to_steps(hourly, 7)


def test_ou_reproducible() -> None:
    a = ornstein_uhlenbeck(np.random.default_rng(7), 1000, 1.0, 0.0, 24.0, 0.25)
    b = ornstein_uhlenbeck(np.random.default_rng(7), 1000, 1.0, 0.0, 24.0, 0.25)
    c = ornstein_uhlenbeck(np.random.default_rng(8), 1000, 1.0, 0.0, 24.0, 0.25)
    assert a.shape == (1000,) and a[0] == 0.0
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_ou_matches_sinergym_loop() -> None:
    sigma, mu, tau, dt = 2.0, 0.5, 3.0, 0.25
    x = ornstein_uhlenbeck(np.random.default_rng(3), 500, sigma, mu, tau, dt)
    eps = np.random.default_rng(3).standard_normal(499)
    ref = np.zeros(500)
    sigma_bis, sqrtdt = sigma * np.sqrt(2.0 / tau), np.sqrt(dt)  # Sinergym's names
    for i in range(499):
        ref[i + 1] = ref[i] + dt * (-(ref[i] - mu) / tau) + sigma_bis * sqrtdt * eps[i]
    np.testing.assert_allclose(x, ref, rtol=1e-10, atol=1e-12)


def test_ou_stationary_statistics() -> None:
    sigma, mu, tau, dt = 1.5, 2.0, 5.0, 0.25
    x = ornstein_uhlenbeck(np.random.default_rng(0), 400_000, sigma, mu, tau, dt)[2000:]
    assert abs(x.std() - sigma) < 0.1 * sigma
    assert abs(x.mean() - mu) < 0.1 * sigma
    with pytest.raises(ValueError):
        ornstein_uhlenbeck(np.random.default_rng(0), 10, 1.0, 0.0, 1.0, 2.0)


def edit_cell(path: Path, line: int, column: int, text: str) -> None:
    """Set field ``column`` (0-based) of file line ``line`` (1-based) to ``text``."""
    lines = path.read_text().splitlines()
    cells = lines[line - 1].split(",")
    cells[column] = text
    lines[line - 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


# (line, 0-based EPW column, text, the error's words). Line 9 is Jan 1 hour 1; line 10 hour 2
# (night); line 21 hour 13 (noon). write_epw's values elsewhere: see write_epw.
BAD_CELLS = [
    (
        21,
        6,
        "95.0",
        "line 21, field dry_bulb (Dry Bulb Temperature): 95.0 °C is outside [-70, 70]",
    ),
    (21, 6, "-90", "line 21, field dry_bulb (Dry Bulb Temperature): -90 °C is outside [-70, 70]"),
    (21, 7, "75", "line 21, field dew_point (Dew Point Temperature): 75 °C is outside [-70, 70]"),
    (21, 8, "-1", "line 21, field rel_humidity (Relative Humidity): -1 % is outside [0, 110]"),
    (21, 8, "111", "line 21, field rel_humidity (Relative Humidity): 111 % is outside [0, 110]"),
    (
        21,
        9,
        "0",
        "line 21, field pressure (Atmospheric Station Pressure): 0 Pa is outside [31000, 120000]",
    ),
    (
        21,
        9,
        "130000",
        "line 21, field pressure (Atmospheric Station Pressure): 130000 Pa is outside "
        "[31000, 120000]",
    ),
    (21, 21, "-1", "line 21, field wind_speed (Wind Speed): -1 m/s is outside [0, 40]"),
    (21, 21, "41", "line 21, field wind_speed (Wind Speed): 41 m/s is outside [0, 40]"),
    (21, 20, "361", "line 21, field wind_direction (Wind Direction): 361 ° is outside [0, 360]"),
    (
        21,
        13,
        "-5",
        "line 21, field ghi (Global Horizontal Radiation): -5 W/m² is outside [0, 1500]",
    ),
    (
        21,
        13,
        "1600",
        "line 21, field ghi (Global Horizontal Radiation): 1600 W/m² is outside [0, 1500]",
    ),
    (
        21,
        12,
        "1200",
        "line 21, field horizontal_ir (Horizontal Infrared Radiation Intensity): 1200 W/m² is "
        "outside [0, 1000]",
    ),
    (
        10,
        13,
        "300",
        "line 10, field ghi (Global Horizontal Radiation): 300 W/m² is above the physically "
        "possible 100 W/m² for that hour",
    ),
    (
        10,
        15,
        "80",
        "line 10, field dhi (Diffuse Horizontal Radiation): 80 W/m² is above the physically "
        "possible 50 W/m² for that hour",
    ),
    (
        21,
        14,
        "1450",
        "line 21, field dni (Direct Normal Radiation): 1450 W/m² is above the physically "
        "possible 1406 W/m² for that hour",
    ),
    (21, 6, "abc", "line 21, field dry_bulb (Dry Bulb Temperature): 'abc' is not a number"),
    (21, 8, "", "line 21, field rel_humidity (Relative Humidity): '' is not a number"),
    (21, 21, "nan", "line 21, field wind_speed (Wind Speed): 'nan' is not a number"),
    (21, 1, "x", "line 21, field month: 'x' is not an integer"),
    (21, 3, "14", "line 21: month/day/hour (1, 1, 14), expected (1, 1, 13)"),
    (
        21,
        9,
        "999999",
        "line 21, field pressure (Atmospheric Station Pressure): 999999 is the EPW "
        "missing-value code (>= 999999) in 1 row",
    ),
    (1, 6, "95", "line 1, field latitude: 95 ° is outside [-90, 90]"),
    (1, 8, "east", "line 1, field tz_hours: 'east' is not a number"),
]


@pytest.mark.parametrize(("line", "column", "text", "words"), BAD_CELLS)
def test_read_epw_refuses_impossible_values(
    tmp_path: Path, line: int, column: int, text: str, words: str
) -> None:
    path = tmp_path / "bad.epw"
    write_epw(path)
    edit_cell(path, line, column, text)
    with pytest.raises(ValueError) as info:
        read_epw(path)
    message = str(info.value)
    assert message.startswith(f"weather file {path}, "), message
    assert words in message, message
    assert "\n" not in message


def test_read_epw_refuses_humid_and_boiling_air(tmp_path: Path) -> None:
    path = tmp_path / "humid.epw"
    write_epw(path)
    edit_cell(path, 21, 6, "45.0")  # 45 °C at 70 % RH: a dew point of 38.6 °C is accepted
    read_epw(path)
    edit_cell(path, 21, 8, "80")  # 45 °C at 80 %: a dew point of 41 °C
    with pytest.raises(
        ValueError,
        match=r"line 21, field rel_humidity .*: 80 % at a dry bulb of "
        r"45 °C is air with a dew point above 40 °C",
    ):
        read_epw(path)
    edit_cell(path, 21, 6, "70")
    edit_cell(path, 21, 8, "100")
    edit_cell(path, 21, 9, "31000")  # vapour pressure above the station pressure
    with pytest.raises(ValueError, match=r"line 21, field rel_humidity .*dew point above 40 °C"):
        read_epw(path)


def test_read_epw_refuses_malformed_rows(tmp_path: Path) -> None:
    path = tmp_path / "short_row.epw"
    write_epw(path)
    lines = path.read_text().splitlines()
    lines[29] = ",".join(lines[29].split(",")[:15])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError) as info:
        read_epw(path)
    assert str(info.value) == (
        f"weather file {path}, line 30: 15 comma-separated fields, an EPW data row has 35 "
        "(this reader needs the first 22, up to Wind Speed)"
    )
    path.write_text("LOCATION,only,a,few\n")
    with pytest.raises(ValueError, match="line 1: expected the EPW LOCATION header"):
        read_epw(path)
    path.write_text("")
    with pytest.raises(ValueError, match="is empty"):
        read_epw(path)


def test_read_epw_accepts_both_ends_of_every_range(tmp_path: Path) -> None:
    # One file per end, each field's extreme on its own hour (the range checks are per row):
    # two reads of a year instead of one per field and end.
    fields = [(n, f) for n, f in W.HOURLY_FIELDS.items() if n not in W.RADIATION_FIELDS]
    # (the sun's height bounds the radiation fields below SOLAR_MAX: test_observation_bounds)
    for end in ("low", "high"):
        path = tmp_path / f"{end}.epw"
        write_epw(path)
        for hour, (name, spec) in enumerate(fields, start=12):
            line = 9 + hour  # 8 header lines, then hour 0
            edit_cell(path, line, spec.column, f"{getattr(spec, end):g}")
            if name == "dry_bulb" and end == "high":
                edit_cell(path, line, 8, "20")  # 70 °C at 70 % RH is too humid; 20 % is not
            if name == "rel_humidity" and end == "high":
                edit_cell(path, line, 6, "10")  # 110 % at 10 °C: supersaturated, cool air
        weather = read_epw(path)
        for hour, (name, spec) in enumerate(fields, start=12):
            assert getattr(weather, name)[hour] == getattr(spec, end), (name, end)


def test_docstring_range_table_is_hourly_fields() -> None:
    rows = {}
    for line in (epw.__doc__ or "").splitlines():
        cells = line.split()
        if cells and cells[0] in W.HOURLY_FIELDS:
            rows[cells[0]] = (
                int(cells[1]),
                float(cells[-2].replace(",", "")),
                float(cells[-1].replace(",", "")),
            )
    assert rows == {name: (f.column + 1, f.low, f.high) for name, f in W.HOURLY_FIELDS.items()}
