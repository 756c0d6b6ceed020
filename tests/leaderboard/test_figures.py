"""The paper's figures: error bars only where there is a spread, values on invisible bars."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.container import ErrorbarContainer

from leaderboard.figures import city_bars_figure


def _frame() -> pd.DataFrame:
    rows = [("Tucson", "jan", "sinergym-rbc", 0, 0.0)]  # one seed, a zero rate
    rows += [("Tucson", "jan", "clue", s, v) for s, v in enumerate([0.04, 0.05, 0.06])]
    rows += [("Tucson", "jan", "default-schedule", 0, 0.30)]
    return pd.DataFrame(rows, columns=["city", "period", "label", "seed", "rate"])


def test_only_labels_with_several_seeds_get_error_bars() -> None:
    fig = city_bars_figure(_frame(), "rate", "%", scale=100.0)
    assert fig is not None
    ax = fig.axes[0]
    bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    assert len(bars) == 1  # clue's, none for the two one-seed labels
    (line,) = bars[0].lines[2]  # the vertical segment
    (segment,) = line.get_segments()
    spread = np.std([4.0, 5.0, 6.0])  # population std, as the tables
    assert np.allclose(segment[:, 1], [5.0 - spread, 5.0 + spread])


def test_a_bar_too_short_to_see_is_labelled_with_its_value() -> None:
    fig = city_bars_figure(_frame(), "rate", "%", scale=100.0)
    assert fig is not None
    texts = [t.get_text() for t in fig.axes[0].texts if t.get_text()]
    assert texts == ["0.0"]  # sinergym-rbc's 0 %, not clue's 5 % or the schedule's 30 %


def test_nothing_to_plot_draws_nothing() -> None:
    assert city_bars_figure(pd.DataFrame(), "rate", "%") is None
    assert city_bars_figure(_frame(), "missing", "%") is None


def test_the_legend_sits_beside_the_panels() -> None:
    fig = city_bars_figure(_frame(), "rate", "%", scale=100.0)
    assert fig is not None
    assert fig.axes[0].get_legend() is None and len(fig.legends) == 1
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "sinergym-rbc",
        "clue",
        "default-schedule",
    ]
