"""DefaultSchedule and SinergymRBC against the epJSON schedule and Sinergym's rule."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents import DefaultSchedule, SinergymRBC
from agents.rule_based import BandedSchedule
from envs.layout import observation_layout

HOURS = np.arange(96) * 0.25  # the step starts of one day, 0.00 .. 23.75
EPJSON = Path(__file__).resolve().parents[2] / "envs" / "buildings" / "5ZoneAutoDXVAV.epJSON"

# The epJSON Htg-SetP-Sch / Clg-SetP-Sch as (until hour, heating, cooling), transcribed.
WEEKDAY = ((7.0, 12.8, 40.0), (18.0, 21.1, 23.9), (24.0, 12.8, 40.0))
WEEKEND_HOLIDAY = ((7.0, 12.8, 40.0), (13.0, 21.1, 23.9), (24.0, 12.8, 32.2))


def expected_day(profile: tuple[tuple[float, float, float], ...]) -> tuple[np.ndarray, ...]:
    """Raw (heating, cooling) ``(96,)`` of a day profile at each step start."""
    heating, cooling = np.empty(96), np.empty(96)
    for i, hour in enumerate(HOURS):
        until, h, c = next(row for row in profile if hour < row[0])
        heating[i], cooling[i] = h, c
        del until
    return heating, cooling


def observations(
    month: int, day: int, day_of_week: int, holiday: int, forecast_steps: int = 20
) -> np.ndarray:
    """A day of observations ``(96, obs_dim)`` with the calendar set and everything else 0."""
    layout = observation_layout(forecast_steps)
    obs = np.zeros((96, layout.dim), dtype=np.float32)
    obs[:, layout.index("month")] = month
    obs[:, layout.index("day_of_month")] = day
    obs[:, layout.index("hour")] = HOURS
    obs[:, layout.index("day_of_week")] = day_of_week
    obs[:, layout.index("holiday")] = holiday
    return obs


def clipped(values: np.ndarray) -> np.ndarray:
    return np.clip(values, 15.0, 30.0).astype(np.float32)


def test_transcription_matches_epjson_file() -> None:
    """The profiles above are the file's own (WeekDays / WeekEnds Holiday / AllOtherDays)."""
    compact = json.loads(EPJSON.read_text())["Schedule:Compact"]

    def profile(name: str, day_type: str) -> list[tuple[float, float]]:
        fields = [f["field"] for f in compact[name]["data"]]
        start = fields.index(f"For: {day_type}") + 1
        rows = []
        while start < len(fields) and str(fields[start]).startswith("Until:"):
            hh, mm = str(fields[start]).split(":", 1)[1].strip().split(":")
            rows.append((int(hh) + int(mm) / 60, float(fields[start + 1])))
            start += 2
        return rows

    for day_type, table in (
        ("WeekDays", WEEKDAY),
        ("AllOtherDays", WEEKDAY),
        ("WeekEnds Holiday", WEEKEND_HOLIDAY),
    ):
        assert profile("Htg-SetP-Sch", day_type) == [(u, h) for u, h, _ in table]
        assert profile("Clg-SetP-Sch", day_type) == [(u, c) for u, _, c in table]


@pytest.mark.parametrize(
    ("label", "month", "day", "day_of_week", "holiday", "profile"),
    [
        ("weekday (Tue Jan 8)", 1, 8, 1, 0, WEEKDAY),
        ("Saturday (Jan 12)", 1, 12, 5, 0, WEEKEND_HOLIDAY),
        ("Sunday (Jan 13)", 1, 13, 6, 0, WEEKEND_HOLIDAY),
        ("holiday on a Monday (Jan 21)", 1, 21, 0, 1, WEEKEND_HOLIDAY),
        ("weekday in July (Wed Jul 10)", 7, 10, 2, 0, WEEKDAY),
    ],
)
def test_default_schedule_reproduces_epjson(
    label, month, day, day_of_week, holiday, profile
) -> None:
    heating, cooling = expected_day(profile)
    action, state = DefaultSchedule().predict(observations(month, day, day_of_week, holiday))
    assert state is None
    assert action.shape == (96, 10) and action.dtype == np.float32
    np.testing.assert_array_equal(
        action[:, :5], np.repeat(clipped(heating)[:, None], 5, 1), err_msg=label
    )
    np.testing.assert_array_equal(
        action[:, 5:], np.repeat(clipped(cooling)[:, None], 5, 1), err_msg=label
    )


def test_default_schedule_range_rule() -> None:
    """12.8 -> 15, 40 -> 30, 32.2 -> 30; occupied values pass unchanged."""
    saturday = DefaultSchedule(shared_setpoints=True).predict(observations(1, 12, 5, 0))[0]
    by_hour = dict(zip(HOURS.tolist(), saturday.tolist(), strict=True))
    assert by_hour[6.75] == [15.0, 30.0]
    assert by_hour[7.0] == pytest.approx([21.1, 23.9])
    assert by_hour[12.75] == pytest.approx([21.1, 23.9])
    assert by_hour[13.0] == [15.0, 30.0]


@pytest.mark.parametrize(
    ("month", "day", "expected"),
    [
        (5, 31, (20.0, 23.5)),
        (6, 1, (23.0, 26.0)),
        (9, 30, (23.0, 26.0)),
        (10, 1, (20.0, 23.5)),
        (1, 1, (20.0, 23.5)),
        (12, 31, (20.0, 23.5)),
    ],
)
def test_sinergym_rbc_season_switch(month: int, day: int, expected) -> None:
    action, _ = SinergymRBC().predict(observations(month, day, 3, 0))
    np.testing.assert_array_equal(action[:, :5], np.full((96, 5), expected[0], np.float32))
    np.testing.assert_array_equal(action[:, 5:], np.full((96, 5), expected[1], np.float32))


@pytest.mark.parametrize("cls", [DefaultSchedule, SinergymRBC, BandedSchedule])
@pytest.mark.parametrize("forecast_steps", [0, 4, 20])
@pytest.mark.parametrize("shared", [False, True])
def test_batched_matches_single(cls, forecast_steps: int, shared: bool) -> None:
    agent = cls(forecast_steps=forecast_steps, shared_setpoints=shared)
    batch = np.concatenate(
        [observations(1, 12, 5, 0, forecast_steps), observations(7, 10, 2, 0, forecast_steps)]
    )
    actions, _ = agent.predict(batch)
    assert actions.shape == (192, 2 if shared else 10)
    for i in range(0, 192, 7):
        single, _ = agent.predict(batch[i])
        assert single.shape == (2 if shared else 10,)
        np.testing.assert_array_equal(single, actions[i])


def test_wrong_observation_size_names_the_fix() -> None:
    with pytest.raises(ValueError, match="forecast_steps"):
        DefaultSchedule(forecast_steps=20).predict(observations(1, 8, 1, 0, forecast_steps=4))


@pytest.mark.parametrize("cls", [DefaultSchedule, SinergymRBC])
def test_non_finite_calendar_gives_occupied_setpoints(cls) -> None:
    obs = observations(7, 10, 6, 0)[:3]  # Sunday in July
    obs[0, 2] = np.nan
    obs[1, :] = np.inf
    action, _ = cls().predict(obs)
    occupied = (21.1, 23.9) if cls is DefaultSchedule else SinergymRBC.WINTER
    np.testing.assert_allclose(action[:2, 0], occupied[0], rtol=1e-6)
    np.testing.assert_allclose(action[:2, 5], occupied[1], rtol=1e-6)
    assert np.isfinite(action).all()


def _occupied(obs: np.ndarray, zones: list[int], value: float = 5.0) -> np.ndarray:
    layout = observation_layout(20)
    obs = obs.copy()
    columns = np.arange(layout.dim)[layout.groups["occupancy"]]
    obs[:, columns[zones]] = value
    return obs


def test_banded_schedule_holds_occupied_zones_inside_the_band() -> None:
    july = _occupied(observations(7, 10, 2, 0), [0, 3])  # zones 1 and 4 occupied all day
    banded, _ = BandedSchedule().predict(july)
    schedule, _ = DefaultSchedule().predict(july)
    noon = int(12 / 0.25)
    # summer band 23-26 °C: the occupied heating 21.1 rises to 23, cooling 23.9 stays
    np.testing.assert_allclose(banded[noon, [0, 3]], 23.0)
    np.testing.assert_allclose(banded[noon, [5, 8]], 23.9, rtol=1e-6)
    # the empty zones keep the schedule, and the night setback 15 / 30 becomes 23 / 26 only
    # where someone is
    np.testing.assert_array_equal(banded[:, [1, 2, 4, 6, 7, 9]], schedule[:, [1, 2, 4, 6, 7, 9]])
    np.testing.assert_allclose(banded[0, [0, 5]], [23.0, 26.0])
    january = _occupied(observations(1, 9, 2, 0), [2])
    banded, _ = BandedSchedule().predict(january)
    np.testing.assert_allclose(banded[noon, [2, 7]], [21.1, 23.5], rtol=1e-6)  # band 20-23.5


def test_banded_schedule_with_shared_setpoints_follows_any_occupied_zone() -> None:
    july = _occupied(observations(7, 10, 2, 0), [4])
    banded, _ = BandedSchedule(shared_setpoints=True).predict(july)
    np.testing.assert_allclose(banded[48], [23.0, 23.9], rtol=1e-6)
    nobody, _ = BandedSchedule(shared_setpoints=True).predict(observations(7, 10, 2, 0))
    np.testing.assert_array_equal(
        nobody, DefaultSchedule(shared_setpoints=True).predict(observations(7, 10, 2, 0))[0]
    )


def test_banded_schedule_counts_an_unreadable_occupancy_as_occupied() -> None:
    july = _occupied(observations(7, 10, 2, 0), [1], np.nan)
    banded, _ = BandedSchedule().predict(july)
    np.testing.assert_allclose(banded[48, 1], 23.0)
    assert np.isfinite(banded).all()


def test_the_rule_based_controllers_take_the_env_s_hemisphere() -> None:
    from envs import FiveZoneEnv

    env = FiveZoneEnv("Sydney", period=("01-15", 1))
    obs, _ = env.reset(seed=0)
    env.close()
    rbc, banded = SinergymRBC.for_env(env), BandedSchedule.for_env(env)
    assert rbc.hemisphere == banded.hemisphere == "south"
    action, _ = rbc.predict(obs)
    assert tuple(action[[0, 5]]) == (23.0, 26.0)  # January is summer in Sydney
    north, _ = SinergymRBC(hemisphere="north").predict(obs)
    assert tuple(north[[0, 5]]) == (20.0, 23.5)
    with pytest.raises(ValueError, match="hemisphere must be one of"):
        BandedSchedule(hemisphere="up")


@pytest.mark.parametrize("cls", [DefaultSchedule, BandedSchedule, SinergymRBC])
@pytest.mark.parametrize("shared", [False, True])
def test_a_remembered_answer_is_the_answer(cls, shared: bool) -> None:
    """One observation's answer is remembered by the values of the fields the controller
    reads: over a month of an env's observations (occupancy and temperatures moving) and
    again on the same observations (every answer remembered), each equals the batch's."""
    import gymnasium as gym

    env = gym.make("CLUE-5Zone-Tucson-v0", period="jul", shared_setpoints=shared)
    obs, _ = env.reset(seed=0)
    rows = [obs]
    env.action_space.seed(0)
    for _ in range(env.unwrapped.n_steps - 1):
        rows.append(env.step(env.action_space.sample())[0])
    controller = cls.for_env(env)
    batch = controller.predict(np.array(rows))[0]
    for _ in range(2):
        single = np.array([controller.predict(row)[0] for row in rows])
        np.testing.assert_array_equal(single, batch)
    assert 0 < len(controller._memo) < len(rows)  # remembered, and found again


@pytest.mark.parametrize("cls", [DefaultSchedule, BandedSchedule, SinergymRBC])
def test_no_field_outside_reads_changes_the_answer(cls) -> None:
    """What makes remembering sound: on random observations inside the box, moving any one
    field the controller does not name in READS (the calendar kept finite) leaves every
    answer as it was."""
    layout = observation_layout()
    rng = np.random.default_rng(5)
    obs = rng.uniform(layout.low, layout.high, (400, layout.dim))
    whole = [layout.index(f) for f in ("month", "day_of_month", "day_of_week", "holiday")]
    obs[:, whole] = np.rint(obs[:, whole])
    controller = cls()
    reference = controller.predict(obs)[0]
    for i, name in enumerate(layout.names):
        if name in controller.READS:
            continue
        moved = obs.copy()
        moved[:, i] = rng.uniform(layout.low[i], layout.high[i], len(obs))
        if name in ("month", "day_of_month", "day_of_week", "holiday"):
            moved[:, i] = np.rint(moved[:, i])
        np.testing.assert_array_equal(controller.predict(moved)[0], reference, err_msg=name)
    # and each field it reads does change some answer (READS names no field it ignores)
    for name in controller.READS:
        i = layout.index(name)
        moved = obs.copy()
        moved[:, i] = rng.uniform(layout.low[i], layout.high[i], len(obs))
        if name.startswith("occupancy"):  # the rule asks only whether anyone is there
            moved[:, i] = np.where(obs[:, i] > 0, 0.0, layout.high[i])
        elif name != "hour":
            moved[:, i] = np.rint(moved[:, i])
        assert (controller.predict(moved)[0] != reference).any(), name
