"""Weather at the accepted extremes keeps every observation inside ``observation_space``.

Synthetic EPW files (written into ``tmp_path``) hold each field of :data:`envs.epw.
HOURLY_FIELDS` at the end of its accepted range, with the most sunshine
:func:`envs.epw.radiation_limits` allows; the env runs a few days on them with and without
noise, and every observation must lie in the layout's bounds and every reward be finite.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from envs import FiveZoneEnv, observation_layout
from envs.epw import DEW_POINT_MAX, HOURLY_FIELDS, HOURS_PER_YEAR, YEAR, radiation_limits
from envs.rules import STEPS_PER_DAY
from envs.weather import RADIATION_STEP_PEAK, HourlyWeather, Location, read_epw, to_steps

LATITUDE, LONGITUDE, TZ, ELEVATION = 33.0, -111.0, -7.0, 700.0
HEADER = [
    f"LOCATION,Extremeville,-,XXX,TEST,999999,{LATITUDE},{LONGITUDE},{TZ},{ELEVATION}",
    "DESIGN CONDITIONS,0",
    "TYPICAL/EXTREME PERIODS,0",
    "GROUND TEMPERATURES,0",
    "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0",
    "COMMENTS 1,synthetic extremes",
    "COMMENTS 2,",
    "DATA PERIODS,1,1,Data,Tuesday, 1/ 1,12/31",
]
SITE = Location("x", "x", "999999", LATITUDE, LONGITUDE, TZ, ELEVATION, "x.epw")


def write_extreme_epw(path: Path, sun: str, **values: float) -> Path:
    """An EPW with constant ``values`` (HourlyWeather field names) and radiation ``sun``:
    ``"none"`` or ``"max"`` (the limits of :func:`radiation_limits` every hour)."""
    fields = {"dry_bulb": 20.0, "dew_point": 10.0, "rel_humidity": 50.0, "pressure": 93000.0}
    fields |= {"wind_speed": 3.0, "wind_direction": 180.0, "horizontal_ir": 350.0} | values
    n = HOURS_PER_YEAR
    radiation = {k: np.zeros(n) for k in ("ghi", "dni", "dhi")}
    if sun == "max":
        radiation = {k: np.floor(v) for k, v in radiation_limits(LATITUDE, LONGITUDE, TZ).items()}
    rows = []
    for i, t in enumerate(pd.date_range(f"{YEAR}-01-01", periods=n, freq="h")):
        cells = ["0"] * 35
        cells[:6] = [str(YEAR), str(t.month), str(t.day), str(t.hour + 1), "60", "?"]
        for name, value in fields.items():
            cells[HOURLY_FIELDS[name].column] = f"{value:g}"
        for name, value in radiation.items():
            cells[HOURLY_FIELDS[name].column] = f"{value[i]:g}"
        rows.append(",".join(cells))
    path.write_text("\n".join(HEADER + rows) + "\n")
    return path


def _low(name: str) -> float:
    return HOURLY_FIELDS[name].low


def _high(name: str) -> float:
    return HOURLY_FIELDS[name].high


#: name -> (period, sun, field values): each field at an end of its accepted range. The hot
#: humid case has the most humid air accepted at 70 °C (23 % RH: a dew point just under
#: DEW_POINT_MAX); RH 110 % is accepted where the air is cool enough.
EXTREMES: dict[str, tuple[tuple[str, int], str, dict[str, float]]] = {
    "cold_dry_windy_thin_air": (
        ("01-10", 2),
        "none",
        {
            "dry_bulb": _low("dry_bulb"),
            "dew_point": _low("dew_point"),
            "rel_humidity": _low("rel_humidity"),
            "pressure": _low("pressure"),
            "wind_speed": _high("wind_speed"),
            "wind_direction": _low("wind_direction"),
            "horizontal_ir": _low("horizontal_ir"),
        },
    ),
    "cold_supersaturated_still_dense_air": (
        ("01-10", 2),
        "none",
        {
            "dry_bulb": _low("dry_bulb"),
            "dew_point": _low("dew_point"),
            "rel_humidity": _high("rel_humidity"),
            "pressure": _high("pressure"),
            "wind_speed": _low("wind_speed"),
            "wind_direction": _high("wind_direction"),
            "horizontal_ir": _low("horizontal_ir"),
        },
    ),
    "hot_dry_windy_thin_air_max_sun": (
        ("07-10", 2),
        "max",
        {
            "dry_bulb": _high("dry_bulb"),
            "dew_point": _low("dew_point"),
            "rel_humidity": _low("rel_humidity"),
            "pressure": _low("pressure"),
            "wind_speed": _high("wind_speed"),
            "horizontal_ir": _high("horizontal_ir"),
        },
    ),
    "hot_humid_windy_dense_air_max_sun": (
        ("07-10", 2),
        "max",
        {
            "dry_bulb": _high("dry_bulb"),
            "dew_point": DEW_POINT_MAX,
            "rel_humidity": 23.0,
            "pressure": _high("pressure"),
            "wind_speed": _high("wind_speed"),
            "horizontal_ir": _high("horizontal_ir"),
        },
    ),
    "warm_supersaturated_windy_thin_air_max_sun": (
        ("07-10", 2),
        "max",
        {
            "dry_bulb": DEW_POINT_MAX,
            "dew_point": DEW_POINT_MAX,
            "rel_humidity": _high("rel_humidity"),
            "pressure": _low("pressure"),
            "wind_speed": _high("wind_speed"),
            "horizontal_ir": _high("horizontal_ir"),
        },
    ),
}


def test_layout_bounds_contain_the_accepted_weather() -> None:
    layout = observation_layout(2)
    for obs_name, field in (
        ("outdoor_temperature", "dry_bulb"),
        ("outdoor_humidity", "rel_humidity"),
        ("wind_speed", "wind_speed"),
    ):
        i = layout.index(obs_name)
        assert layout.low[i] <= HOURLY_FIELDS[field].low
        assert layout.high[i] >= HOURLY_FIELDS[field].high
        for k in (1, 2):
            j = layout.index(f"forecast_{obs_name}_{k}")
            assert (layout.low[j], layout.high[j]) == (layout.low[i], layout.high[i])
    i = layout.index("solar_radiation")
    assert layout.low[i] == 0.0
    assert layout.high[i] >= RADIATION_STEP_PEAK * HOURLY_FIELDS["ghi"].high
    zones = layout.groups["zone_temperature"]
    assert np.all(layout.low[zones] <= HOURLY_FIELDS["dry_bulb"].low)


def test_step_radiation_peaks_at_seven_sixths_of_the_hour() -> None:
    """One hour of sun between dark hours: its steps are 5/6, 7/6, 7/6, 5/6 of its mean, the
    most :func:`to_steps` can give; the layout's bound covers it."""
    hourly = one_sunny_hour(12, HOURLY_FIELDS["ghi"].high)
    steps = to_steps(hourly)
    peak = steps.ghi.max()
    assert peak == pytest.approx(RADIATION_STEP_PEAK * HOURLY_FIELDS["ghi"].high)
    np.testing.assert_allclose(
        steps.ghi[48:52] / HOURLY_FIELDS["ghi"].high, [5 / 6, 7 / 6, 7 / 6, 5 / 6]
    )
    layout = observation_layout(0)
    assert peak <= layout.high[layout.index("solar_radiation")]


def one_sunny_hour(hour: int, value: float) -> HourlyWeather:
    """Constant weather with ``value`` W/m² of global radiation in one hour of the year."""
    zeros = np.zeros(HOURS_PER_YEAR)
    ghi = zeros.copy()
    ghi[hour] = value
    return HourlyWeather(
        location=SITE,
        dry_bulb=zeros + 20,
        dew_point=zeros + 10,
        rel_humidity=zeros + 50,
        pressure=zeros + 1e5,
        wind_speed=zeros + 3,
        wind_direction=zeros,
        ghi=ghi,
        dni=zeros,
        dhi=zeros,
        horizontal_ir=zeros + 300,
    )


@pytest.fixture(scope="module")
def extreme_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One folder for the module, so the clean and noisy runs share each file's parsed year."""
    return tmp_path_factory.mktemp("extremes")


@pytest.mark.parametrize("noise", [False, True], ids=["clean", "noisy"])
@pytest.mark.parametrize("case", sorted(EXTREMES))
def test_extreme_weather_stays_in_the_observation_space(
    extreme_dir: Path, case: str, noise: bool
) -> None:
    period, sun, values = EXTREMES[case]
    path = extreme_dir / f"{case}.epw"
    if not path.exists():
        write_extreme_epw(path, sun, **values)
        read_epw(path)  # accepted
    env = FiveZoneEnv(
        weather=path, period=period, warmup_days=1, weather_noise=noise, forecast_noise=noise
    )
    space = env.observation_space
    rng = np.random.default_rng(0)
    for seed in (0, 1) if noise else (0,):
        obs, _ = env.reset(seed=seed)
        assert space.contains(obs), f"{case}: reset observation outside the bounds"
        truncated = False
        while not truncated:
            action = rng.uniform(15.0, 30.0, env.action_space.shape).astype(np.float32)
            obs, reward, _, truncated, info = env.step(action)
            outside = np.flatnonzero((obs < space.low) | (obs > space.high) | ~np.isfinite(obs))
            assert outside.size == 0, (
                f"{case}, step {info['step']}: {[env.layout.names[i] for i in outside[:4]]} = "
                f"{obs[outside[:4]].tolist()} outside the observation space"
            )
            assert np.isfinite(reward), f"{case}, step {info['step']}: reward {reward}"
    assert info["step"] == period[1] * STEPS_PER_DAY - 1
