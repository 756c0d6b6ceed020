"""The paper's figures from leaderboard job records and logs (matplotlib, Agg, no pyplot).

Each function takes the per-job frame of :func:`leaderboard.aggregate.episode_frame` (plus the
logs where it needs steps), writes one PNG and returns its path, or returns None when the
suite has no jobs of that shape (e.g. no ``e_star`` sweep, no ``days`` sweep).

* :func:`per_city_bars` — Fig. 10 (occupied violation rate) and Fig. 11 (energy) per city;
* :func:`knob_sweep` — Fig. 12: CLUE's e* variants, violations against energy;
* :func:`data_efficiency` — Fig. 9: cumulative reward against days of data;
* :func:`decision_times` — Fig. 14: the distribution of per-step decision times per agent;
* :func:`trajectory` — Fig. 13: one day with the fallback steps shaded
  (:func:`clue_gym.plots.plot_day`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["data_efficiency", "decision_times", "knob_sweep", "per_city_bars", "trajectory"]


def _figure(width: float = 8.0, height: float = 4.0) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _spread(frame: pd.DataFrame, by: list[str], metric: str) -> pd.DataFrame:
    """Mean and std over seeds per group, the std the tables report (population, ddof=0),
    NaN where a group has one seed (a spread of one run is not a spread)."""
    stats = frame.groupby(by, sort=False)[metric].agg(["mean", "count"])
    stats["std"] = frame.groupby(by, sort=False)[metric].std(ddof=0)
    stats.loc[stats["count"] < 2, "std"] = np.nan
    return stats


def per_city_bars(
    frame: pd.DataFrame, metric: str, ylabel: str, path: Path, scale: float = 1.0
) -> Path | None:
    """Grouped bars: x = city, one bar per label, one panel per period; error bars = std over
    seeds (none for one seed), values written on bars too short to see.

    Args:
        frame: one row per job (``city, period, label, seed, <metric>``).
        metric: the column to plot (``violation_rate_occupied``: Fig. 10; ``energy_kwh``:
            Fig. 11).
        ylabel: the axis label.
        path: the PNG.
        scale: multiplies the values (100 for percent).
    """
    fig = city_bars_figure(frame, metric, ylabel, scale)
    if fig is None:
        return None
    fig.savefig(path, dpi=110)
    return path


def city_bars_figure(
    frame: pd.DataFrame, metric: str, ylabel: str, scale: float = 1.0
) -> Figure | None:
    """The figure of :func:`per_city_bars` (None when there is nothing to plot)."""
    if frame.empty or metric not in frame:
        return None
    periods = list(dict.fromkeys(frame["period"]))
    fig = _figure(4.0 + 3.0 * len(periods), 4.0)
    axes = np.atleast_1d(fig.subplots(1, len(periods), squeeze=False)[0])
    labels = list(dict.fromkeys(frame["label"]))  # every panel: same slots, same colours
    for ax, period in zip(axes, periods, strict=True):
        part = frame[frame["period"] == period]
        stats = _spread(part, ["city", "label"], metric)
        cities = list(dict.fromkeys(part["city"]))
        width = 0.8 / max(len(labels), 1)
        top = float(np.nanmax(np.abs(stats["mean"].to_numpy(float)))) * scale if len(stats) else 0
        for i, label in enumerate(labels):
            means = np.array([stats["mean"].get((c, label), np.nan) * scale for c in cities])
            stds = np.array([stats["std"].get((c, label), np.nan) * scale for c in cities])
            x = np.arange(len(cities)) + (i - (len(labels) - 1) / 2) * width
            bars = ax.bar(x, means, width, label=label)
            spread = np.isfinite(stds)  # one seed: no error bar (nothing to show)
            if spread.any():
                ax.errorbar(
                    x[spread],
                    means[spread],
                    yerr=stds[spread],
                    fmt="none",
                    ecolor="k",
                    capsize=2,
                    lw=1,
                )
            # a bar too short to see gets its value written, so 0 reads as 0, not as missing
            small = [f"{v:.1f}" if np.isfinite(v) and abs(v) < 0.02 * top else "" for v in means]
            ax.bar_label(bars, small, fontsize="x-small", padding=1)
        ax.set_xticks(np.arange(len(cities)), cities)
        ax.set_title(period)
        ax.set_ylabel(ylabel)
    # beside the panels, not on them: a suite may show a dozen agents
    fig.legend(*axes[-1].get_legend_handles_labels(), loc="outside right upper", fontsize="small")
    return fig


def knob_sweep(frame: pd.DataFrame, configs: Mapping[str, Mapping], path: Path) -> Path | None:
    """Fig. 12: per city-period, CLUE's mean (energy, occupied violation rate) per e*.

    Args:
        frame: one row per job; the ``clue`` jobs outside sweeps or in an ``e_star`` sweep
            are used.
        configs: job key → the job's resolved agent config (reads ``e_star``).
        path: the PNG.
    """
    clue = frame[(frame["agent"] == "clue") & frame["sweep_keys"].isin(["", "e_star"])].copy()
    if clue.empty:
        return None
    clue["e_star"] = [configs.get(k, {}).get("e_star", np.nan) for k in clue["key"]]
    groups = [
        (name, g)
        for name, g in clue.groupby(["city", "period"], sort=False)
        if g["e_star"].nunique() >= 2
    ]
    if not groups:
        return None
    fig = _figure(5.0 * len(groups), 4.0)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    for ax, ((city, period), group) in zip(axes, groups, strict=True):
        points = group.groupby("e_star")[["energy_kwh", "violation_rate_occupied"]].mean()
        ax.plot(points["energy_kwh"], 100 * points["violation_rate_occupied"], "o-")
        for e_star, row in points.iterrows():
            ax.annotate(
                f"e*={e_star:g}",
                (row["energy_kwh"], 100 * row["violation_rate_occupied"]),
                textcoords="offset points",
                xytext=(4, 4),
                fontsize="small",
            )
        ax.set_xlabel("HVAC energy, kWh")
        ax.set_ylabel("occupied violation rate, %")
        ax.set_title(f"CLUE knob sweep: {city}, {period}")
    fig.savefig(path, dpi=110)
    return path


def data_efficiency(frame: pd.DataFrame, configs: Mapping[str, Mapping], path: Path) -> Path | None:
    """Fig. 9: cumulative reward against days of data, one line per agent (≥ 2 budgets).

    Args:
        frame: one row per job; jobs outside sweeps or in a ``days`` sweep are used.
        configs: job key → the job's resolved agent config (reads ``days``).
        path: the PNG.
    """
    data = frame[frame["sweep_keys"].isin(["", "days"])].copy()
    data["days"] = [configs.get(k, {}).get("days", np.nan) for k in data["key"]]
    data = data[np.isfinite(data["days"].astype(float))]
    groups = [
        (name, g)
        for name, g in data.groupby(["city", "period"], sort=False)
        if g.groupby("agent")["days"].nunique().max() >= 2
    ]
    if not groups:
        return None
    fig = _figure(5.0 * len(groups), 4.0)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    for ax, ((city, period), group) in zip(axes, groups, strict=True):
        for agent, part in group.groupby("agent", sort=False):
            if part["days"].nunique() < 2:
                continue
            stats = _spread(part, ["days"], "cumulative_reward")
            ax.errorbar(
                stats.index,
                stats["mean"],
                yerr=np.nan_to_num(stats["std"]),  # one seed: 0, no bar
                marker="o",
                capsize=2,
                label=agent,
            )
        ax.set_xscale("log")
        ax.set_xlabel("days of data")
        ax.set_ylabel("cumulative reward")
        ax.set_title(f"data efficiency: {city}, {period}")
        ax.legend(fontsize="small")
    fig.savefig(path, dpi=110)
    return path


def decision_times(times: Mapping[str, np.ndarray], path: Path) -> Path | None:
    """Fig. 14: box plots of per-step decision time (ms, log scale), one per label.

    Args:
        times: label → ``(n_steps,)`` decision times, ms, pooled over its jobs.
        path: the PNG.
    """
    times = {k: v[np.isfinite(v) & (v > 0)] for k, v in times.items()}
    times = {k: v for k, v in times.items() if v.size}
    if not times:
        return None
    fig = _figure(max(6.0, 1.0 * len(times)), 4.0)
    ax = fig.subplots()
    ax.boxplot(list(times.values()), showfliers=False)
    ax.set_xticks(np.arange(1, len(times) + 1), list(times), rotation=30, ha="right")
    ax.set_yscale("log")
    ax.set_ylabel("decision time per step, ms")
    ax.set_title("decision time per agent (whiskers 1.5 IQR, outliers hidden)")
    fig.savefig(path, dpi=110)
    return path


def trajectory(log: pd.DataFrame, step_hours: float, title: str, path: Path) -> Path:
    """Fig. 13: the one-day plot of a log, fallback steps shaded."""
    from clue_gym.plots import plot_day

    plot_day(log, step_hours=step_hours, title=title, path=path)
    return path
