"""leaderboard.bench: one timed episode per agent, printed as a table."""

from __future__ import annotations

import pytest

from leaderboard.bench import AGENTS, Timing, format_rows, main, time_agent


def test_every_benched_agent_is_registered() -> None:
    from clue_gym.agents_registry import agent_names

    assert {agent for _, agent, _ in AGENTS} <= set(agent_names())


def test_a_timed_day_of_the_schedule_counts_its_steps() -> None:
    timing = time_agent("default-schedule", "default-schedule", {}, "Tucson", "01-08:1")
    assert timing.steps == 96
    assert timing.setup_s >= 0 and timing.episode_s > 0
    assert timing.total_s == pytest.approx(timing.setup_s + timing.episode_s)


def test_a_bare_loop_and_energyplus_are_timed_the_same_way() -> None:
    bare = time_agent("sinergym-rbc", "sinergym-rbc", {}, "Tucson", "01-08:1", bare=True)
    assert bare.steps == 96 and bare.episode_s > 0


@pytest.mark.energyplus
def test_the_energyplus_env_is_timed_on_its_own_id(monkeypatch) -> None:
    import gymnasium as gym

    from envs.energyplus.cosim import cosimulation_available

    if not cosimulation_available():
        pytest.skip("needs the energyplus extra")
    made, make = [], gym.make
    monkeypatch.setattr(gym, "make", lambda env_id, **kw: made.append(env_id) or make(env_id, **kw))
    timing = time_agent(
        "default-schedule", "default-schedule", {}, "Tucson", "01-08:1", energyplus=True
    )
    assert timing.steps == 96 and made == ["CLUE-5Zone-Tucson-EnergyPlus-v0"]


def test_the_table_has_a_row_per_agent() -> None:
    rows = [Timing("a", 1.0, 2.0, 3.0, 4.0, 96), Timing("b", 0.5, 0.5, 0.1, 0.2, 96)]
    lines = format_rows(rows).splitlines()
    assert len(lines) == 4 and lines[2].split()[:4] == ["a", "1.0", "2.0", "3.0"]


def test_bad_arguments_are_usage_errors(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--threads", "0"])
    assert info.value.code == 2 and "--threads" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["--period", "13-01:2"])
    assert info.value.code == 2 and "MM-DD:DAYS" in capsys.readouterr().err
