"""FiveZoneEnv's constructor arguments: a wrong type is a TypeError, a wrong value a ValueError,
each naming the argument, the value given and what is expected (``envs.arguments``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from envs import FiveZoneEnv, parse_period
from envs.arguments import ArgumentTypeError, check_holidays, check_period
from envs.rules import STEPS_PER_DAY, YEAR_STEPS
from envs.weather import CITIES, UnknownCityError

DAY = ("01-09", 1)
FLAGS = ("shared_setpoints", "forecast_noise", "weather_noise")


def make(**kwargs: object) -> FiveZoneEnv:
    return FiveZoneEnv(**{"period": DAY, "warmup_days": 0, **kwargs})  # type: ignore[arg-type]


def refuses(error: type[Exception], message: str, **kwargs: object) -> None:
    """Making the env with ``kwargs`` raises exactly ``error`` with exactly ``message``."""
    with pytest.raises(error) as info:
        make(**kwargs)
    assert type(info.value) is error
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (
            "12-25",
            "holidays must be an iterable of 'MM-DD' strings, got the single string '12-25'; "
            "wrap it: holidays=('12-25',)",
        ),
        (
            b"12-25",
            "holidays must be an iterable of 'MM-DD' strings, got the single string b'12-25'; "
            "wrap it: holidays=(b'12-25',)",
        ),
        (
            1225,
            "holidays must be an iterable of 'MM-DD' strings such as ('01-01', '12-25'), got "
            "int 1225",
        ),
        (
            None,
            "holidays must be an iterable of 'MM-DD' strings such as ('01-01', '12-25'), got None",
        ),
        ((12, 25), "holidays must hold 'MM-DD' strings such as '12-25', got int 12"),
    ],
)
def test_holidays_of_the_wrong_type(value: object, message: str) -> None:
    refuses(ArgumentTypeError, message, holidays=value)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (
            "12-32",
            "holiday '12-32' is not a valid 'MM-DD' date of a non-leap year (e.g. '01-09' for "
            "January 9)",
        ),
        (
            "02-29",
            "holiday '02-29' is not a valid 'MM-DD' date of a non-leap year (e.g. '01-09' for "
            "January 9)",
        ),
        (
            "13-01",
            "holiday '13-01' is not a valid 'MM-DD' date of a non-leap year (e.g. '01-09' for "
            "January 9)",
        ),
        ("1-1", "holiday '1-1' is not a 'MM-DD' date with two-digit month and day (e.g. '07-04')"),
        (
            "12/25",
            "holiday '12/25' is not a 'MM-DD' date with two-digit month and day (e.g. '07-04')",
        ),
    ],
)
def test_holidays_that_are_not_dates(value: str, message: str) -> None:
    refuses(ValueError, message, holidays=("01-01", value))


def test_holidays_any_iterable_sorted_and_distinct() -> None:
    assert check_holidays(["12-25", "01-01", "12-25"]) == ("01-01", "12-25")
    assert check_holidays({"07-04"}) == ("07-04",)
    assert check_holidays(h for h in ("05-01",)) == ("05-01",)
    assert check_holidays(()) == ()
    env = make(period=("12-25", 1), holidays=["12-25"])
    obs, _ = env.reset(seed=0)
    assert obs[env.layout.index("holiday")] == 1.0


@pytest.mark.parametrize("name", FLAGS)
@pytest.mark.parametrize(
    ("value", "given"), [("yes", "str 'yes'"), (1, "int 1"), (1.0, "float 1.0"), (None, "None")]
)
def test_flags_are_bools_only(name: str, value: object, given: str) -> None:
    refuses(ArgumentTypeError, f"{name} must be True or False, got {given}", **{name: value})


@pytest.mark.parametrize("name", FLAGS)
def test_flags_accept_numpy_bools(name: str) -> None:
    env = make(**{name: np.bool_(True)})
    assert getattr(env, name) is True


PERIOD_FORMS = "'year', a month ('jan' .. 'dec') or a (start, days) pair"
BAD_PERIOD_TYPES = [
    (5, f"period must be {PERIOD_FORMS}, got int 5"),
    (True, f"period must be {PERIOD_FORMS}, got bool True"),
    (1.5, f"period must be {PERIOD_FORMS}, got float 1.5"),
    (None, f"period must be {PERIOD_FORMS}, got None"),
    ({"start": "01-09"}, f"period must be {PERIOD_FORMS}, got dict {{'start': '01-09'}}"),
    (
        (1.0, 3),
        "period start must be a 'MM-DD' date or an integer day of the year 1..365, got float 1.0",
    ),
    (
        (None, 3),
        "period start must be a 'MM-DD' date or an integer day of the year 1..365, got None",
    ),
    (("01-09", 2.5), "period days must be an integer in 1..3650, got float 2.5"),
    (("01-09", True), "period days must be an integer in 1..3650, got bool True"),
    (("01-09", "3"), "period days must be an integer in 1..3650, got str '3'"),
]
BAD_PERIOD_VALUES = [
    (
        "january",
        "unknown period 'january': use 'year', a month (jan, feb, mar, apr, may, jun, jul, aug, "
        "sep, oct, nov, dec) or (start, days) with start 'MM-DD' or a day of the year, e.g. "
        "('12-25', 7)",
    ),
    (
        "12-25",
        "unknown period '12-25': use 'year', a month (jan, feb, mar, apr, may, jun, jul, aug, "
        "sep, oct, nov, dec) or (start, days) with start 'MM-DD' or a day of the year, e.g. "
        "('12-25', 7)",
    ),
    (("01-09",), f"period must be {PERIOD_FORMS}; got a tuple of length 1: ('01-09',)"),
    (("01-09", 3, 4), f"period must be {PERIOD_FORMS}; got a tuple of length 3: ('01-09', 3, 4)"),
    (("01-09", -3), "period days must be an integer in 1..3650, got -3"),
    (("01-09", 0), "period days must be an integer in 1..3650, got 0"),
    (("01-09", 3651), "period days must be an integer in 1..3650, got 3651"),
    ((0, 3), "period start day 0 outside 1..365"),
    ((366, 3), "period start day 366 outside 1..365"),
    (
        ("02-30", 1),
        "period start '02-30' is not a valid 'MM-DD' date of a non-leap year (e.g. '01-09' for "
        "January 9)",
    ),
    (
        ("13-01", 3),
        "period start '13-01' is not a valid 'MM-DD' date of a non-leap year (e.g. '01-09' for "
        "January 9)",
    ),
]


@pytest.mark.parametrize(("value", "message"), BAD_PERIOD_TYPES)
def test_period_of_the_wrong_type(value: object, message: str) -> None:
    refuses(ArgumentTypeError, message, period=value)
    with pytest.raises(ValueError, match="period"):  # also a ValueError, as it was before
        parse_period(value)  # type: ignore[arg-type]


@pytest.mark.parametrize(("value", "message"), BAD_PERIOD_VALUES)
def test_period_of_the_wrong_value(value: object, message: str) -> None:
    refuses(ValueError, message, period=value)


def test_period_forms() -> None:
    assert check_period("JAN") == (0, 31 * STEPS_PER_DAY, "jan")
    assert check_period("year") == (0, YEAR_STEPS, "year")
    assert (
        check_period(["01-09", 2]) == check_period((9, 2)) == (8 * STEPS_PER_DAY, 192, "01-09+2d")
    )
    assert check_period(("01-09", np.int64(2)))[1] == 2 * STEPS_PER_DAY
    assert check_period((np.int32(9), 2))[0] == 8 * STEPS_PER_DAY


def test_city_type_and_value() -> None:
    refuses(
        ArgumentTypeError,
        "city must be a string, a city key such as 'Pittsburgh' (envs.CITIES), got int 5; for "
        "your own EPW file pass weather='path.epw'",
        city=5,
    )
    refuses(
        ArgumentTypeError,
        "city must be a string, a city key such as 'Pittsburgh' (envs.CITIES), got None; for "
        "your own EPW file pass weather='path.epw'",
        city=None,
    )
    message = (
        f"unknown city 'Atlantis'; valid keys: {', '.join(CITIES)} (or pass weather='file.epw')"
    )
    refuses(UnknownCityError, message, city="Atlantis")
    assert issubclass(UnknownCityError, ValueError) and issubclass(UnknownCityError, KeyError)
    assert make(city="new york").city == "NewYork"


@pytest.mark.parametrize(
    ("name", "value", "error", "message"),
    [
        (
            "forecast_steps",
            2.0,
            ArgumentTypeError,
            f"forecast_steps must be an integer in 0..{YEAR_STEPS}, got float 2.0",
        ),
        (
            "forecast_steps",
            True,
            ArgumentTypeError,
            f"forecast_steps must be an integer in 0..{YEAR_STEPS}, got bool True",
        ),
        (
            "forecast_steps",
            "20",
            ArgumentTypeError,
            f"forecast_steps must be an integer in 0..{YEAR_STEPS}, got str '20'",
        ),
        (
            "forecast_steps",
            -1,
            ValueError,
            f"forecast_steps must be an integer in 0..{YEAR_STEPS}, got -1",
        ),
        (
            "forecast_steps",
            YEAR_STEPS + 1,
            ValueError,
            f"forecast_steps must be an integer in 0..{YEAR_STEPS}, got {YEAR_STEPS + 1}",
        ),
        (
            "warmup_days",
            7.0,
            ArgumentTypeError,
            "warmup_days must be an integer in 0..60, got float 7.0",
        ),
        (
            "warmup_days",
            None,
            ArgumentTypeError,
            "warmup_days must be an integer in 0..60, got None",
        ),
        ("warmup_days", -1, ValueError, "warmup_days must be an integer in 0..60, got -1"),
        ("warmup_days", 61, ValueError, "warmup_days must be an integer in 0..60, got 61"),
        (
            "reward",
            "comfort",
            ValueError,
            "reward must be one of 'clue', 'sinergym', got 'comfort'",
        ),
        ("reward", None, ArgumentTypeError, "reward must be one of 'clue', 'sinergym', got None"),
        ("reward", 1, ArgumentTypeError, "reward must be one of 'clue', 'sinergym', got int 1"),
        (
            "render_mode",
            "human",
            ValueError,
            "render_mode must be one of None, 'rgb_array', got 'human'",
        ),
        (
            "render_mode",
            True,
            ArgumentTypeError,
            "render_mode must be one of None, 'rgb_array', got bool True",
        ),
        (
            "building",
            5,
            ArgumentTypeError,
            "building must be None or a path of a building data file, got int 5",
        ),
        (
            "weather",
            5,
            ArgumentTypeError,
            "weather must be None or a path of an .epw file, got int 5",
        ),
        (
            "weather",
            "weather.csv",
            ValueError,
            "weather must be an .epw file path, got 'weather.csv'",
        ),
    ],
)
def test_other_arguments(name: str, value: object, error: type[Exception], message: str) -> None:
    refuses(error, message, **{name: value})


def test_missing_files(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.epw"
    refuses(FileNotFoundError, f"weather file {missing} not found", weather=missing)
    with pytest.raises(FileNotFoundError, match="building file .*nowhere.json not found"):
        make(building=tmp_path / "nowhere.json")


def test_valid_arguments_are_stored_normalised() -> None:
    env = make(
        forecast_steps=np.int64(4), warmup_days=np.int32(1), reward="sinergym", render_mode=None
    )
    assert type(env.forecast_steps) is int and env.forecast_steps == 4
    assert env.warmup_steps == STEPS_PER_DAY
    assert env.reward_mode == "sinergym" and env.render_mode is None
    assert env.reset(seed=0)[0].shape == env.observation_space.shape
