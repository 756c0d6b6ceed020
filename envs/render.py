"""``render_mode="rgb_array"``: the recent trajectory drawn with matplotlib (Agg)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from envs.layout import N_ZONES
from envs.rules import STEPS_PER_DAY
from envs.schema import RECORD

if TYPE_CHECKING:
    from envs.five_zone_env import FiveZoneEnv

WINDOW_STEPS = STEPS_PER_DAY


def render_trajectory(env: FiveZoneEnv, window: int = WINDOW_STEPS) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 picture of the last ``window`` steps: zone temperatures against
    the comfort band, the heating/cooling setpoints and the outdoor temperature."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    t = env._t
    lo = max(0, t - window)
    rec = env._records[lo:t]
    steps = np.arange(lo, t) * env.step_hours
    fig = Figure(figsize=(8, 4), dpi=80)
    ax = fig.add_subplot(1, 1, 1)
    if t > 0:
        idx = env.warmup_steps + np.arange(lo, t)
        band = env._arrays.comfort[idx]
        ax.fill_between(
            steps, band[:, 0], band[:, 1], color="tab:green", alpha=0.15, label="comfort band"
        )
        temps = RECORD.get(rec, "temp")
        for z in range(N_ZONES):
            ax.plot(steps, temps[:, z], lw=1.2, label=f"zone {z + 1}")
        ax.step(
            steps,
            RECORD.get(rec, "hsp").mean(axis=1),
            "r--",
            lw=1,
            where="post",
            label="heating sp (mean)",
        )
        ax.step(
            steps,
            RECORD.get(rec, "csp").mean(axis=1),
            "b--",
            lw=1,
            where="post",
            label="cooling sp (mean)",
        )
        ax2 = ax.twinx()
        ax2.plot(steps, env._arrays.t_out[idx], color="gray", lw=1, label="outdoor")
        ax2.set_ylabel("outdoor °C")
    ax.set_xlabel("hours since episode start")
    ax.set_ylabel("°C")
    ax.set_title(f"{env.city} {env.period_label}: step {t}/{env.n_steps}")
    if t > 0:
        ax.legend(loc="upper left", fontsize=6, ncol=3)
    fig.tight_layout()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
