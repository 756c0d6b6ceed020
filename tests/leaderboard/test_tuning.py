"""CLUE's defaults are what the committed tuning suite chose, by the rule it states."""

from __future__ import annotations

import pytest

from agents.clue.agent import CLUEConfig
from leaderboard.suite import load_suite
from leaderboard.tuning import MAX_ENERGY_RATIO, TUNING_DIR, tuning_table


def test_tuning_set_never_touches_january_or_july() -> None:
    for job in load_suite("tuning").jobs:
        assert not job.period.startswith(("01-", "07-", "jan", "jul")), job.period


def _suite(name: str) -> str:
    return str(TUNING_DIR.parents[2] / "leaderboard" / "suites" / f"{name}.yaml")


def _chosen(suite: str, directory):
    table = tuning_table(directory)
    assert set(table["weeks"]) == {6}
    eligible = table[table["eligible"] & table.index.str.startswith("clue ")]
    assert (eligible["energy_ratio"] <= MAX_ENERGY_RATIO).all()
    chosen = eligible["violation_rate_occupied"].idxmin()
    return {j.label: j for j in load_suite(suite).jobs}[chosen].config()


def test_clue_e_star_is_the_tuning_suites_choice() -> None:
    assert CLUEConfig().e_star == _chosen("tuning", TUNING_DIR).e_star


def test_clue_fallback_is_the_fallback_suites_choice() -> None:
    options = _chosen(_suite("fallback"), TUNING_DIR.parent / "fallback")
    config = CLUEConfig()
    assert (config.e_star, config.fallback) == (options.e_star, options.fallback)


def test_the_comfort_margin_is_round_7s_choice() -> None:
    """The shared margin was chosen last by tuning round 7 (``comfort_margin.yaml``), on
    CLUE at its other defaults."""
    options = _chosen(_suite("comfort_margin"), TUNING_DIR.parent / "comfort_margin")
    assert CLUEConfig().comfort_margin == options.comfort_margin == 0.4


@pytest.mark.parametrize(
    "name",
    [
        "fallback",
        "band_sample",
        "mppi",
        "margin_sigma",
        "online_data",
        "comfort_margin",
        "filter_floor",
        "power_model",
    ],
)
def test_the_later_rounds_never_touch_january_or_july(name: str) -> None:
    for job in load_suite(_suite(name)).jobs:
        assert not job.period.startswith(("01-", "07-", "jan", "jul")), job.period


def test_no_results_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(ValueError, match="no finished tuning jobs"):
        tuning_table(tmp_path)


def test_the_power_model_is_round_9s_choice() -> None:
    """Round 9 (``power_model.yaml``) kept the effort model over the deadband model."""
    options = _chosen(_suite("power_model"), TUNING_DIR.parent / "power_model")
    assert CLUEConfig().power_model == options.power_model == "effort"
