"""Uncertainty threshold translation (paper Eq. 11) against known answers and brute force."""

from __future__ import annotations

import numpy as np
import pytest

from agents.clue.threshold import (
    PAPER_E_STARS,
    ThresholdResult,
    threshold_table,
    translate_threshold,
)


def brute_force(sigma: np.ndarray, abs_error: np.ndarray, e_star: float) -> tuple[float, float]:
    """(ε, accuracy) by trying every candidate directly; the first (smallest) best wins."""
    u = np.unique(sigma)
    top = u[-1] + 0.5 * (u[-1] - u[-2]) if u.size > 1 else (1.5 * u[0] if u[0] > 0 else 0.5)
    candidates = [0.5 * u[0]] if u[0] > 0 else []
    candidates += list(0.5 * (u[:-1] + u[1:])) + [top]
    large = abs_error > e_star
    best = (np.nan, -1.0)
    for eps in candidates:
        accuracy = np.mean((sigma > eps) == large)
        if accuracy > best[1]:
            best = (eps, accuracy)
    return best


def test_separable_data_recovers_the_separating_threshold() -> None:
    """Errors are large exactly when σ > 0.6: ε lands between 0.55 and 0.65, accuracy 1."""
    sigma = np.round(np.arange(0.05, 1.0, 0.05), 2)  # 0.05 .. 0.95
    abs_error = np.where(sigma > 0.6, 2.0, 0.2)
    result = translate_threshold(sigma, abs_error, e_star=1.0)
    assert isinstance(result, ThresholdResult)
    assert result.epsilon == pytest.approx(0.625)  # midpoint of 0.60 and 0.65
    assert result.accuracy == 1.0 and result.precision == 1.0 and result.recall == 1.0
    assert result.positives == result.flagged == 7
    assert result.n == sigma.size and result.dropped == 0


@pytest.mark.parametrize("seed", range(5))
def test_matches_brute_force_on_random_data(seed: int) -> None:
    rng = np.random.default_rng(seed)
    sigma = np.round(rng.gamma(2.0, 0.3, 300), 2)  # rounded: many ties
    abs_error = np.abs(rng.normal(0.0, 0.5 + sigma))
    for e_star in (0.1, 0.5, 1.0, 2.0, 5.0):
        result = translate_threshold(sigma, abs_error, e_star)
        eps, accuracy = brute_force(sigma, abs_error, e_star)
        assert result.accuracy == pytest.approx(accuracy)
        assert result.epsilon == pytest.approx(eps)
        flagged = sigma > result.epsilon
        large = abs_error > e_star
        assert result.flagged == flagged.sum() and result.positives == large.sum()
        if flagged.any():
            assert result.precision == pytest.approx((flagged & large).sum() / flagged.sum())
        if large.any():
            assert result.recall == pytest.approx((flagged & large).sum() / large.sum())


def test_nothing_large_flags_nothing_and_precision_is_nan() -> None:
    sigma = np.array([0.1, 0.2, 0.3])
    result = translate_threshold(sigma, np.zeros(3), e_star=1.0)
    assert result.flagged == 0 and result.epsilon > sigma.max()
    assert result.accuracy == 1.0
    assert np.isnan(result.precision) and np.isnan(result.recall)


def test_everything_large_flags_everything_with_a_positive_epsilon() -> None:
    sigma = np.array([0.2, 0.4, 0.8])
    result = translate_threshold(sigma, np.full(3, 5.0), e_star=1.0)
    assert result.flagged == 3 and result.epsilon == pytest.approx(0.1)
    assert result.precision == 1.0 and result.recall == 1.0


def test_ties_go_to_the_smallest_epsilon() -> None:
    # Flag all (1 wrong) or flag none (1 wrong) or between (2 wrong): flag all wins.
    sigma = np.array([1.0, 2.0])
    abs_error = np.array([3.0, 0.0])
    result = translate_threshold(sigma, abs_error, e_star=1.0)
    assert result.epsilon == pytest.approx(0.5) and result.accuracy == 0.5


def test_zero_sigma_is_never_flagged() -> None:
    result = translate_threshold(np.zeros(4), np.full(4, 9.0), e_star=1.0)
    assert result.flagged == 0 and result.epsilon > 0


def test_any_shape_and_nan_rows_dropped() -> None:
    sigma = np.array([[0.1, 0.9], [np.nan, 0.8], [0.2, np.inf]])
    abs_error = np.array([[0.0, 3.0], [1.0, np.nan], [0.1, 2.0]])
    result = translate_threshold(sigma, abs_error, e_star=1.0)
    assert result.n == 3 and result.dropped == 3
    assert result.accuracy == 1.0


@pytest.mark.parametrize(
    ("sigma", "abs_error", "e_star", "match"),
    [
        (np.ones(3), np.ones(4), 1.0, "shape"),
        (np.ones((2, 3)), np.ones((3, 2)), 1.0, "shape"),
        (np.array([]), np.array([]), 1.0, "no finite"),
        (np.array([np.nan]), np.array([1.0]), 1.0, "no finite"),
        (np.array([-0.1]), np.array([1.0]), 1.0, "sigma must be >= 0"),
        (np.array([0.1]), np.array([-1.0]), 1.0, "absolute error"),
        (np.array([0.1]), np.array([1.0]), -1.0, "e_star"),
        (np.array([0.1]), np.array([1.0]), np.nan, "e_star"),
    ],
)
def test_bad_input_raises(sigma, abs_error, e_star, match) -> None:
    with pytest.raises(ValueError, match=match):
        translate_threshold(sigma, abs_error, e_star)


def test_table_has_one_row_per_e_star_matching_translate() -> None:
    rng = np.random.default_rng(7)
    sigma = rng.uniform(0.0, 1.5, 200)
    abs_error = np.abs(rng.normal(0.0, 2.0 * sigma))
    table = threshold_table(sigma, abs_error)
    assert list(table.columns[:5]) == ["e_star", "epsilon", "accuracy", "precision", "recall"]
    assert table["e_star"].tolist() == list(PAPER_E_STARS)
    for row in table.itertuples():
        result = translate_threshold(sigma, abs_error, row.e_star)
        assert row.epsilon == result.epsilon and row.accuracy == result.accuracy


@pytest.mark.parametrize("seed", range(5))
def test_recall_at_accuracy_is_the_most_cautious_epsilon_above_the_floor(seed: int) -> None:
    """Brute force: of all candidates with accuracy >= 0.9, the smallest ε; rare large errors
    (5 %) make Eq. 11 flag little, the floor rule catches more of them."""
    rng = np.random.default_rng(seed)
    sigma = np.round(rng.gamma(2.0, 0.1, 600), 3)
    abs_error = np.abs(rng.normal(0.0, 0.1 + 0.4 * (sigma > np.quantile(sigma, 0.9)), 600))
    e_star = 0.5
    result = translate_threshold(sigma, abs_error, e_star, "recall@accuracy", 0.9)
    large = abs_error > e_star
    candidates = np.concatenate([[0.0], np.unique(sigma)])  # "flag from each σ on"
    ok = [c for c in candidates if np.mean((sigma > c) == large) >= 0.9]
    flagged = sigma > result.epsilon
    assert result.accuracy >= 0.9
    assert flagged.sum() == (sigma > min(ok)).sum()
    paper = translate_threshold(sigma, abs_error, e_star)
    assert result.recall >= paper.recall and result.epsilon <= paper.epsilon


def test_recall_at_accuracy_falls_back_to_eq_11_below_the_floor() -> None:
    rng = np.random.default_rng(0)
    sigma, abs_error = rng.random(200), rng.random(200)  # σ says nothing: accuracy ~0.5
    result = translate_threshold(sigma, abs_error, 0.5, "recall@accuracy", 0.99)
    assert result == translate_threshold(sigma, abs_error, 0.5, "accuracy")


@pytest.mark.parametrize(
    ("rule", "floor", "match"), [("f1", 0.9, "rule must be one of"), ("accuracy", 1.5, "min_acc")]
)
def test_bad_rule_or_floor_raises(rule, floor, match) -> None:
    with pytest.raises(ValueError, match=match):
        translate_threshold(np.ones(3), np.ones(3), 0.5, rule, floor)
