"""One-day trajectory plot of an evaluation log, like the CLUE paper's one-day analysis.

Per zone: air temperature against the comfort band, the applied heating and cooling setpoints,
steps where the agent fell back to its safe controller shaded, and the outdoor temperature on a
twin axis; a last panel shows total HVAC power. Figures are built with
:class:`matplotlib.figure.Figure` and the Agg canvas (no pyplot, no display needed).
"""

from __future__ import annotations

import datetime as dt
from os import PathLike

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from clue_gym.metrics import zone_columns

__all__ = ["default_day", "plot_day"]


def default_day(log: pd.DataFrame) -> dt.date:
    """The first weekday (Mon–Fri) of episode 0 with any occupied zone-step, else its first day.

    Args:
        log: the evaluation log (``timestamp``, ``episode``, ``occupied_<z>`` columns).
    """
    first = log[log["episode"] == log["episode"].min()]
    stamps = pd.to_datetime(first["timestamp"])
    occupied = first[zone_columns(first, "occupied")].to_numpy(bool).any(axis=1)
    candidates = stamps[(stamps.dt.day_of_week < 5).to_numpy() & occupied]
    chosen = candidates.iloc[0] if len(candidates) else stamps.iloc[0]
    return chosen.date()


def plot_day(
    log: pd.DataFrame,
    *,
    step_hours: float,
    day: str | dt.date | None = None,
    episode: int = 0,
    title: str = "",
    path: str | PathLike[str] | None = None,
) -> Figure:
    """Plot one day of an evaluation log.

    Args:
        log: the evaluation log (see :mod:`clue_gym.metrics`); also reads ``timestamp``,
            ``zone_temperature_<z>``, ``heating_setpoint_<z>``, ``cooling_setpoint_<z>``,
            ``comfort_low``, ``comfort_high``, ``outdoor_temperature``, ``power_w`` and,
            when present, ``decision_fallback``.
        step_hours: step length in hours (timestamps are step starts; temperatures are at the
            step's end).
        day: the calendar day to show (``"2021-01-05"`` or a date); None picks
            :func:`default_day`.
        episode: which episode of the log.
        title: figure title.
        path: where to save a PNG, or None.

    Returns:
        The figure (one row per zone plus a power row).
    """
    frame = log[log["episode"] == episode]
    day = default_day(frame) if day is None else pd.Timestamp(day).date()
    stamps = pd.to_datetime(frame["timestamp"])
    rows = frame[(stamps.dt.date == day).to_numpy()]
    if rows.empty:
        first, last = stamps.iloc[0].date(), stamps.iloc[-1].date()
        raise ValueError(
            f"day {day} is not in episode {episode} of the log; pick a day from {first} to {last}"
        )
    start = pd.to_datetime(rows["timestamp"]).to_numpy()
    end = start + np.timedelta64(int(round(step_hours * 3600)), "s")
    zones = zone_columns(rows, "zone_temperature")
    fig = Figure(figsize=(10, 2.0 * (len(zones) + 1)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(zones) + 1, 1, sharex=True)
    fallback = rows["decision_fallback"].to_numpy(bool) if "decision_fallback" in rows else None
    twins = [_zone_panel(ax, rows, z, start, end, fallback) for z, ax in enumerate(axes[:-1], 1)]
    power = axes[-1]
    power.step(start, rows["power_w"].to_numpy(float) / 1000.0, where="post", color="k", lw=1)
    power.set_ylabel("HVAC kW")
    power.set_xlabel(f"{day:%a %Y-%m-%d}")
    handles, labels = axes[0].get_legend_handles_labels()
    more = twins[0].get_legend_handles_labels()
    handles, labels = handles + more[0], labels + more[1]
    fig.legend(
        handles, labels, loc="outside lower center", ncols=min(len(labels), 6), fontsize="small"
    )
    if title:
        fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def _zone_panel(
    ax: Axes,
    rows: pd.DataFrame,
    z: int,
    start: np.ndarray,
    end: np.ndarray,
    fallback: np.ndarray | None,
) -> Axes:
    """One zone's temperature, band (shaded where occupied), setpoints and fallback shading;
    returns the outdoor twin axis.

    ``start``/``end``: ``(n_steps,)`` datetime64 step starts and ends; ``fallback``: ``(n_steps,)``.
    """
    # The band counts only while the zone is occupied (the metrics' occupied rate): shade it
    # there, and draw its edges thin elsewhere, so the night setback is not read as failure.
    occupied = (
        rows[f"occupied_{z}"].to_numpy(bool)
        if f"occupied_{z}" in rows
        else np.ones(len(rows), bool)
    )
    low, high = rows["comfort_low"].to_numpy(float), rows["comfort_high"].to_numpy(float)
    # each step drawn over [start, end) exactly: its two edges, its value at both
    edges = np.column_stack([start, end]).ravel()
    ax.fill_between(
        edges,
        np.repeat(low, 2),
        np.repeat(high, 2),
        where=np.repeat(occupied, 2),
        color="tab:green",
        alpha=0.15,
        lw=0,
        label="comfort band (occupied)",
    )
    for edge in (low, high):  # the band's edges, thin, where it does not count
        ax.plot(edges, np.repeat(np.where(occupied, np.nan, edge), 2), color="tab:green", lw=0.6)
    for kind, color in (("heating", "tab:red"), ("cooling", "tab:blue")):
        ax.step(
            start,
            rows[f"{kind}_setpoint_{z}"].to_numpy(float),
            where="post",
            color=color,
            ls="--",
            lw=1,
            label=f"{kind} setpoint",
        )
    ax.plot(
        end,
        rows[f"zone_temperature_{z}"].to_numpy(float),
        color="k",
        lw=1.5,
        label="zone temperature",
    )
    if fallback is not None and fallback.any():
        spans = zip(start[fallback], end[fallback], strict=True)
        for i, (s, e) in enumerate(spans):
            ax.axvspan(
                s, e, color="tab:orange", alpha=0.25, lw=0, label="fallback" if i == 0 else None
            )
    ax.set_ylabel(f"zone {z} °C")
    twin = ax.twinx()
    twin.plot(
        end,
        rows["outdoor_temperature"].to_numpy(float),
        color="tab:gray",
        lw=1,
        alpha=0.7,
        label="outdoor (right axis)",
    )
    twin.set_ylabel("outdoor °C", color="tab:gray")
    twin.tick_params(axis="y", colors="tab:gray")
    return twin
