"""GP inputs and targets per zone, from the public observation layout (paper Table 1).

Shared by the planning layer (:mod:`agents.planning`: the disturbance horizon it plans over),
CLUE (:mod:`agents.clue`) and DE-MBRL (:mod:`agents.de_mbrl`), which learn on the same inputs;
so it lives beside them, not inside one agent's folder.

Per zone z the GP sees the paper's eight state-action variables:

=====  ======================  ====================================================
index  feature                 from
=====  ======================  ====================================================
0      outdoor dry bulb        ``outdoor_temperature`` (or its forecast)
1      outdoor humidity        ``outdoor_humidity``
2      wind speed              ``wind_speed``
3      solar radiation         ``solar_radiation`` (global horizontal)
4      occupants of zone z     ``occupancy_z``
5      zone air temperature    ``zone_temperature_z`` at the step's start
6      heating setpoint z      action
7      cooling setpoint z      action
=====  ======================  ====================================================

and predicts the change of its air temperature over the 15-minute step, ``T_z' − T_z``
(``target="change"``), or the next temperature itself (``target="next"``, the paper's
literal output). With the change, the GP's constant prior mean means "no change", which is what
a zone does when nothing drives it; ``python -m agents.clue.bench --accuracy`` measures both.

Inputs and targets are standardised by a :class:`Standardizer` whose statistics travel with the
kernel hyperparameters: the meta-learned prior carries the statistics of the reference data, so
a lengthscale means the same in every building it is applied to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from envs import FORECAST_VARIABLES, N_ZONES, observation_layout

N_FEATURES = 8
FEATURE_NAMES = (
    "outdoor_temperature",
    "outdoor_humidity",
    "wind_speed",
    "solar_radiation",
    "occupancy",
    "zone_temperature",
    "heating_setpoint",
    "cooling_setpoint",
)
WEATHER = 4  # the first four disturbances are weather, then the five occupant counts
assert FORECAST_VARIABLES[:WEATHER] == FEATURE_NAMES[:WEATHER]


def disturbances_now(observations: np.ndarray, forecast_steps: int) -> np.ndarray:
    """The nine disturbances of the current step, in forecast order.

    Args:
        observations: ``(..., obs_dim)``.
        forecast_steps: F of the observation layout.

    Returns:
        ``(..., 9)``: outdoor temperature, humidity, wind, solar, occupancy 1..5.
    """
    layout = observation_layout(forecast_steps)
    return np.concatenate(
        [layout.get(observations, "weather"), layout.get(observations, "occupancy")], axis=-1
    )


def disturbance_horizon(observation: np.ndarray, forecast_steps: int, horizon: int) -> np.ndarray:
    """The disturbances of steps t..t+H-1 from one observation and its forecast.

    Args:
        observation: ``(obs_dim,)``.
        forecast_steps: F; must be at least ``horizon - 1``.
        horizon: H.

    Returns:
        ``(H, 9)``.
    """
    if forecast_steps < horizon - 1:
        raise ValueError(
            f"planning horizon {horizon} needs forecast_steps >= {horizon - 1}, "
            f"the env has {forecast_steps}; make the env with forecast_steps="
            f"{horizon - 1} or more, or shorten the horizon"
        )
    layout = observation_layout(forecast_steps)
    now = disturbances_now(observation, forecast_steps)
    future = np.stack(
        [layout.get(observation, f"forecast_{v}") for v in FORECAST_VARIABLES], axis=-1
    )
    return np.concatenate([now[None, :], future[: horizon - 1]], axis=0)


def zone_inputs(
    disturbance: torch.Tensor, temperature: torch.Tensor, action: torch.Tensor
) -> torch.Tensor:
    """Stack the per-zone GP inputs (Table 1).

    Args:
        disturbance: ``(..., 9)`` or ``(9,)`` (broadcast over the batch).
        temperature: ``(..., 5)`` zone air temperatures.
        action: ``(..., 10)`` heating setpoints 1..5 then cooling setpoints 1..5.

    Returns:
        ``(5, ..., 8)``: zone-major so that the five zones are the GP batch dimension.
    """
    batch = temperature.shape[:-1]
    weather = disturbance[..., :WEATHER].expand(*batch, WEATHER)
    occupancy = disturbance[..., WEATHER:].expand(*batch, N_ZONES)
    heating, cooling = action[..., :N_ZONES], action[..., N_ZONES:]
    per_zone = torch.stack([occupancy, temperature, heating, cooling], dim=-1)  # (..., 5, 4)
    weather = weather.unsqueeze(-2).expand(*batch, N_ZONES, WEATHER)
    x = torch.cat([weather, per_zone], dim=-1)  # (..., 5, 8)
    return x.movedim(-2, 0)


@dataclass(frozen=True)
class Standardizer:
    """Affine standardisation of the GP inputs and targets, per zone.

    Attributes:
        x_mean, x_std: ``(5, 8)``.
        y_mean, y_std: ``(5,)``.
    """

    x_mean: torch.Tensor
    x_std: torch.Tensor
    y_mean: torch.Tensor
    y_std: torch.Tensor

    @classmethod
    def fit(cls, x: torch.Tensor, y: torch.Tensor) -> Standardizer:
        """Statistics of inputs ``(5, n, 8)`` and targets ``(5, n)``; constant columns get 1."""
        x_std = x.std(dim=1)
        y_std = y.std(dim=1)
        return cls(
            x.mean(dim=1),
            torch.where(x_std > 1e-6, x_std, torch.ones_like(x_std)),
            y.mean(dim=1),
            torch.where(y_std > 1e-6, y_std, torch.ones_like(y_std)),
        )

    def inputs(self, x: torch.Tensor) -> torch.Tensor:
        """Standardise ``(5, ..., 8)`` inputs."""
        shape = (N_ZONES,) + (1,) * (x.dim() - 2) + (N_FEATURES,)
        return (x - self.x_mean.view(shape)) / self.x_std.view(shape)

    def targets(self, y: torch.Tensor) -> torch.Tensor:
        """Standardise ``(5, ...)`` targets."""
        shape = (N_ZONES,) + (1,) * (y.dim() - 1)
        return (y - self.y_mean.view(shape)) / self.y_std.view(shape)

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {
            "x_mean": self.x_mean,
            "x_std": self.x_std,
            "y_mean": self.y_mean,
            "y_std": self.y_std,
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, torch.Tensor]) -> Standardizer:
        return cls(*(state[k].to(torch.float64) for k in ("x_mean", "x_std", "y_mean", "y_std")))

    def to(self, device: torch.device | str, dtype: torch.dtype) -> Standardizer:
        return Standardizer(
            *(
                t.to(device=device, dtype=dtype)
                for t in (self.x_mean, self.x_std, self.y_mean, self.y_std)
            )
        )


TARGETS = ("change", "next")


def transitions(
    observations: np.ndarray,
    actions: np.ndarray,
    next_temperature: np.ndarray,
    forecast_steps: int,
    target: str = "change",
) -> tuple[torch.Tensor, torch.Tensor]:
    """GP training pairs from recorded transitions.

    Args:
        observations: ``(n, obs_dim)``.
        actions: ``(n, 10)`` applied setpoints.
        next_temperature: ``(n, 5)`` zone temperatures at the step's end.
        forecast_steps: F of the observations.
        target: ``"change"`` (``T' − T``) or ``"next"`` (``T'``).

    Returns:
        ``x (5, n, 8)`` raw inputs and ``y (5, n)`` targets, float64.
    """
    if target not in TARGETS:
        raise ValueError(f"target must be one of {TARGETS}, got {target!r}")
    layout = observation_layout(forecast_steps)
    temperature = torch.as_tensor(layout.get(observations, "zone_temperature"), dtype=torch.float64)
    x = zone_inputs(
        torch.as_tensor(disturbances_now(observations, forecast_steps), dtype=torch.float64),
        temperature,
        torch.as_tensor(actions, dtype=torch.float64),
    )
    y = torch.as_tensor(next_temperature, dtype=torch.float64)
    if target == "change":
        y = y - temperature
    return x, y.T.contiguous()
