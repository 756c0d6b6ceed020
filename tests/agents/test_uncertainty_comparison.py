"""The Table 2 experiment at a tiny budget: shapes, ranges, seeds, and the flag arithmetic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.uncertainty_comparison import (
    ComparisonConfig,
    flag_scores,
    uncertainty_comparison,
)

TINY = ComparisonConfig(
    train_steps=200,
    eval_days=1,
    seeds=(0, 1),
    scratch_iterations=3,
    finetune_iterations=2,
    hidden=(8,),
    epochs=2,
    folds=2,
)


def test_flag_scores_count_the_confusion_matrix() -> None:
    sigma = np.array([[0.1, 0.9, 0.9, 0.1]] * 5)
    error = np.array([[0.0, 2.0, 0.0, 2.0]] * 5)
    scores = flag_scores(sigma, error, np.full(5, 0.5), 1.0)
    assert scores == {"mae": 1.0, "accuracy": 0.5, "precision": 0.5, "recall": 0.5}
    none = flag_scores(sigma, error * 0, np.full(5, 5.0), 1.0)
    assert math.isnan(none["precision"]) and math.isnan(none["recall"])


def test_table_has_one_row_per_model_over_the_seeds() -> None:
    table = uncertainty_comparison("Pittsburgh", "feb", TINY)
    assert list(table["model"]) == ["DE", "GP", "GP-M"]
    assert (table["seeds"] == 2).all()
    assert (table["mae_mean"] > 0).all() and (table["mae_std"] >= 0).all()
    assert ((table["accuracy_mean"] >= 0) & (table["accuracy_mean"] <= 1)).all()


def test_config_validates() -> None:
    with pytest.raises(ValueError, match="unknown models"):
        ComparisonConfig(models=("RF",))
