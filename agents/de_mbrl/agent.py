"""DE-MBRL (MB²C, Ding et al. 2020): a deep ensemble dynamics model planned with MPPI.

The paper's main baseline. Building an agent (:meth:`DEMBRLAgent.for_env`, or
:meth:`DEMBRLAgent.from_dataset`):

1. history: ``config.days`` days just before the evaluated period, collected like CLUE's
   (:func:`agents.de_mbrl.data.collect_history`, which repeats the TMY year with other seeds
   beyond 365 days). The paper's model-error study trains on 120,000 steps (1,250 days);
   MB²C reports 183 days as enough, the default here;
2. the ensemble (:mod:`agents.de_mbrl.ensemble`): M = 5 MLPs on CLUE's GP inputs and targets
   (one network over all zones with a zone one-hot, which measured better than one per
   zone; ``joint=False`` for the latter), bootstrap and random initialisation per member,
   Adam lr 1e-3, weight decay 1e-5, 150 epochs;
3. the power model of the planning reward, fitted like CLUE's.

Deciding: :class:`agents.planning.agent.PlanningAgent`, the same planner, groups, warm start,
reward (with λ·σ from the ensemble variance) and fallback as CLUE, without the confidence
filter: DE-MBRL is "CLUE w/o CB" with the ensemble in place of the GP, and nothing else.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Self

import torch

from agents.data import HistoryFields
from agents.de_mbrl.ensemble import (
    DeepEnsemble,
    EnsembleDynamics,
    TrainingConfig,
    network_inputs,
)
from agents.features import N_FEATURES, Standardizer, transitions
from agents.planning.agent import PlanningAgent, load_checkpoint
from agents.planning.mppi import PlannerFields, check_device
from agents.planning.reward import (
    PowerModel,
    fit_power_model,
    power_model_from_state,
    power_model_state,
)
from envs import N_ZONES

__all__ = ["DEMBRLAgent", "DEMBRLConfig", "fit_ensemble"]

FORMAT = "clue-gym/de-mbrl-agent/1"


@dataclass(frozen=True)
class DEMBRLConfig(HistoryFields, PlannerFields):
    """Everything that defines a DE-MBRL agent (the paper's settings by default)."""

    days: int = 183
    """Days of history just before the evaluated period (MB²C: 183; the paper's model-error
    study (its first figure): 1,250 = 120,000 steps of default-controller data, i.e.
    ``perturb=False``)."""
    members: int = 5
    """M, ensemble members."""
    joint: bool = True
    """One network per member over all zones (zone one-hot input), else one per zone; joint
    measured better (:mod:`agents.de_mbrl.ensemble`)."""
    hidden: tuple[int, ...] = (64, 64)
    """Hidden layer widths of each network. At 64×64 a K = 1000, H = 20 decision takes a median
    80 ms on this 2-core machine, 106 ms on one thread (``python -m agents.de_mbrl.bench --days
    7``), most of it the 20 forward passes of 5 members over 5,000 rows; the second layer's
    cost grows with the square of the width."""
    epochs: int = 150
    """Training epochs."""
    learning_rate: float = 1e-3
    """Adam learning rate."""
    weight_decay: float = 1e-5
    """Adam weight decay."""
    batch_size: int = 256
    """Transitions per Adam step."""
    perturb: bool = True
    """Collect the history with operator overrides (see :mod:`agents.data`)."""
    seed: int = 0
    """Seeds data collection, initialisation, bootstraps, batches and planning."""
    device: str = "cpu"
    """Torch device of training and planning ("cuda" where available)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_device(self.device)
        if self.days < 1 or self.members < 1:
            raise ValueError(f"days and members must be >= 1, got {self.days}, {self.members}")
        object.__setattr__(self, "hidden", tuple(int(h) for h in self.hidden))
        if not self.hidden or min(self.hidden) < 1:
            raise ValueError(f"hidden must hold layer widths >= 1, got {self.hidden}")
        self.training  # noqa: B018 - TrainingConfig checks its own fields, before any data

    @property
    def training(self) -> TrainingConfig:
        return TrainingConfig(
            epochs=self.epochs,
            learning_rate=self.learning_rate,
            weight_decay=self.weight_decay,
            batch_size=self.batch_size,
        )


def _network(config: DEMBRLConfig, seed: int = 0) -> DeepEnsemble:
    if config.joint:
        return DeepEnsemble(
            config.members, config.hidden, zones=1, inputs=N_FEATURES + N_ZONES, seed=seed
        )
    return DeepEnsemble(config.members, config.hidden, seed=seed)


def fit_ensemble(
    x: torch.Tensor, y: torch.Tensor, config: DEMBRLConfig = DEMBRLConfig(), progress: bool = False
) -> EnsembleDynamics:
    """Standardise and train an ensemble on transitions.

    Args:
        x: ``(5, n, 8)`` raw inputs (:func:`agents.features.transitions`).
        y: ``(5, n)`` temperature changes, °C.
        config: members, widths, training settings, seed and device.
        progress: show the training bar.
    """
    if not (torch.isfinite(x).all() and torch.isfinite(y).all()):
        raise ValueError("training data contain NaN or inf; drop those transitions first")
    standardizer = Standardizer.fit(x.double(), y.double())
    ensemble = _network(config, config.seed).to(config.device)
    s32 = standardizer.to(config.device, torch.float32)
    xs = network_inputs(s32.inputs(x.to(config.device, torch.float32)), config.joint)
    ys = s32.targets(y.to(config.device, torch.float32))
    ensemble.fit(
        xs,
        ys.reshape(1, -1) if config.joint else ys,
        config.training,
        seed=config.seed,
        progress=progress,
    )
    return EnsembleDynamics(ensemble, standardizer, config.device)


class DEMBRLAgent(PlanningAgent):
    """DE-MBRL for the five-zone env; see the module docstring.

    Args:
        model: the trained ensemble.
        power: the planning reward's power model.
        config: the agent's config.
        forecast_steps: F of the env's observations.
        reward_mode: the env's reward mode.
        shared_setpoints: act with 2 values.
        hemisphere: the comfort band's seasons, the env's (:class:`PlanningAgent`).
    """

    model: EnsembleDynamics  # the planning layer's DynamicsModel, here the trained ensemble

    def __init__(
        self,
        model: EnsembleDynamics,
        power: PowerModel,
        config: DEMBRLConfig,
        forecast_steps: int = 20,
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        *,
        hemisphere: str = "north",
    ) -> None:
        self.config = config
        super().__init__(
            model,
            power,
            None,
            config.mppi,
            forecast_steps,
            reward_mode,
            shared_setpoints,
            config.seed,
            config.device,
            config.comfort_margin,
            config.fallback,
            config.band_sample,
            hemisphere=hemisphere,
            margin_sigmas=config.margin_sigmas,
        )

    @classmethod
    def from_dataset(
        cls,
        data: Any,
        config: DEMBRLConfig = DEMBRLConfig(),
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        progress: bool = False,
        hemisphere: str = "north",
    ) -> Self:
        """Train a DE-MBRL agent on a :class:`agents.data.Dataset`."""
        x, y = transitions(
            data.observations, data.actions, data.next_zone_temperature, data.forecast_steps
        )
        model = fit_ensemble(x, y, config, progress)
        power = fit_power_model(config.power_model, data)
        return cls(
            model,
            power,
            config,
            data.forecast_steps,
            reward_mode,
            shared_setpoints,
            hemisphere=hemisphere,
        )

    @classmethod
    def for_env(
        cls, env: Any, config: DEMBRLConfig = DEMBRLConfig(), progress: bool = False
    ) -> Self:
        """Collect ``config.days`` of history before ``env``'s period and train the agent."""
        from agents.data import history_env
        from agents.de_mbrl.data import collect_history

        base = env.unwrapped
        data = collect_history(
            history_env(env, config.history_world),
            config.days,
            seed=config.seed,
            perturb=config.perturb,
            progress=progress,
        )
        return cls.from_dataset(
            data,
            config,
            getattr(base, "reward_mode", "clue"),
            bool(getattr(base, "shared_setpoints", False)),
            progress,
            getattr(base, "hemisphere", "north"),
        )

    # -- persistence --------------------------------------------------------------------
    def save(self, path: str | PathLike[str]) -> None:
        """Write the trained agent (tensors and JSON config; loads with ``weights_only``)."""
        weights = {k: v.detach().cpu() for k, v in self.model.ensemble.state_dict().items()}
        torch.save(
            {
                "format": FORMAT,
                "config": json.dumps(dataclasses.asdict(self.config)),
                "reward_mode": self.reward_mode,
                "forecast_steps": self.forecast_steps,
                "shared_setpoints": self.shared_setpoints,
                "hemisphere": self.hemisphere,
                "ensemble": weights,
                "standardizer": {
                    k: v.cpu() for k, v in self.model.standardizer.state_dict().items()
                },
                "power": power_model_state(self.power),
            },
            Path(path),
        )

    @classmethod
    def load(cls, path: str | PathLike[str]) -> Self:
        """Read an agent written by :meth:`save`."""
        blob = load_checkpoint(path, FORMAT, "DE-MBRL agent", "DEMBRLAgent.save(path)")
        config = DEMBRLConfig(**json.loads(blob["config"]))
        ensemble = _network(config)
        ensemble.load_state_dict(blob["ensemble"])
        standardizer = Standardizer.from_state_dict(blob["standardizer"])
        model = EnsembleDynamics(ensemble, standardizer, config.device)
        return cls(
            model,
            power_model_from_state(blob["power"]),
            config,
            blob["forecast_steps"],
            blob["reward_mode"],
            blob["shared_setpoints"],
            hemisphere=blob.get("hemisphere", "north"),  # files before it: the north's band
        )

    def __repr__(self) -> str:
        return (
            f"DEMBRLAgent(members={self.config.members}, hidden={self.config.hidden}, "
            f"days={self.config.days})"
        )
