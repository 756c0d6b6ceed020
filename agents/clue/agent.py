"""The CLUE agent: GP dynamics + threshold translation + confidence-aware MPPI + fallback.

Building an agent (:meth:`CLUEAgent.for_env`, or :meth:`CLUEAgent.from_dataset` with data in
hand):

1. history: ``config.days`` days just before the evaluated period (:func:`agents.data.collect`,
   the building's schedule with operator overrides);
2. the GP (:mod:`agents.clue.gp`) starts from the shipped meta-learned prior
   (:mod:`agents.clue.meta_kernel`) and is fine-tuned on the history (200 Adam steps, lr 1e-2,
   the paper's settings); ``prior="scratch"`` is the paper's "GP" baseline (800 steps from the
   default initialisation, standardised on the history itself);
3. ε from e* (Eq. 11, :mod:`agents.clue.threshold`) on *held-out* predictions of the history:
   each day predicted by the GP conditioned on the other days. On its own training points an
   exact GP nearly interpolates, so in-sample errors would say nothing about model error.
   One ε per zone: each zone has its own GP and prior σ, so a pooled ε could lie above a
   zone's largest possible σ and never filter it, even far off the data;
4. the power model of the planning reward (:class:`agents.planning.reward.EffortPowerModel`).

Deciding (:meth:`CLUEAgent.predict`, from :class:`agents.planning.agent.PlanningAgent`, the
plumbing CLUE shares with DE-MBRL and the oracle): the shared planner
(:mod:`agents.planning.mppi`) with one group per zone, the planning posterior (exact first
step, sparse after it), the filter ``σ₁ > ε`` per zone (skipped with ``confidence=False``:
"CLUE w/o CB"), and the building's schedule (:class:`agents.rule_based.DefaultSchedule`) for
every zone left without a sequence, and for the whole action if the observation is not finite
or planning fails.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Self

import numpy as np
import torch

from agents.clue.gp import GPDynamics, KernelHyperparameters
from agents.clue.posterior import DEFAULT_INDUCING, PlanningPosterior
from agents.clue.threshold import PAPER_E_STARS, threshold_table, translate_threshold
from agents.features import transitions
from agents.planning.agent import PlanningAgent, load_checkpoint
from agents.planning.mppi import PlannerFields
from agents.planning.reward import EffortPowerModel
from envs import N_ZONES, observation_layout
from envs.rules import STEPS_PER_DAY

FORMAT = "clue-gym/clue-agent/1"


@dataclass(frozen=True)
class CLUEConfig(PlannerFields):
    """Everything that defines a CLUE agent (the paper's settings by default)."""

    days: int = 7
    """Days of the target building's history (just before the evaluated period)."""
    confidence: bool = True
    """Use the first-step filter and the fallback (False: the paper's "CLUE w/o CB")."""
    e_star: float = 0.5
    """e*, the acceptable one-step model error (°C) translated into ε (Eq. 11)."""
    prior: str = "meta"
    """"meta" (the shipped meta-learned prior), "scratch" (default initialisation), or a path."""
    finetune_iterations: int = 200
    """Adam steps of fine-tuning from the meta prior."""
    scratch_iterations: int = 800
    """Adam steps of kernel learning from scratch."""
    learning_rate: float = 1e-2
    """Adam learning rate of kernel learning."""
    loss: str = "mse"
    """Fine-tuning loss: "mse" (Eq. 9 on held-out 4-hour blocks, the loss the meta prior is
    learned with) or "mll" (marginal likelihood). ``python -m agents.clue.bench --accuracy``
    prints one-step MAE 0.153 °C for "mse" against 0.174 °C for "mll" (Pittsburgh, Jan)."""
    kernel: str = "full"
    """"full" Θ (Eq. 3) or "ard" (diagonal); must match a meta prior's."""
    inducing: int = DEFAULT_INDUCING
    """Inducing inputs of the sparse posterior after the first step."""
    perturb: bool = True
    """Collect the history with operator overrides (see :mod:`agents.data`)."""
    seed: int = 0
    """Seeds data collection, kernel learning and planning."""
    device: str = "cpu"
    """Torch device of planning ("cuda" where available)."""

    def __post_init__(self) -> None:
        if self.kernel not in ("full", "ard"):
            raise ValueError(f"kernel must be 'full' or 'ard', got {self.kernel!r}")
        if self.loss not in ("mse", "mll"):
            raise ValueError(f"loss must be 'mse' or 'mll', got {self.loss!r}")
        if self.e_star <= 0:
            raise ValueError(f"e_star must be > 0 °C, got {self.e_star}")
        if self.days < 2:
            raise ValueError(
                f"days must be >= 2 (threshold translation holds out days), got {self.days}"
            )


def heldout_day_predictions(
    gp: GPDynamics, steps_per_day: int = STEPS_PER_DAY
) -> tuple[torch.Tensor, torch.Tensor]:
    """Each day of the history predicted by the GP conditioned on the other days.

    Returns:
        ``abs_error (5, n)`` °C and ``sigma (5, n)`` latent std °C.
    """
    n = gp.n
    errors, sigmas = (
        torch.empty(N_ZONES, n, dtype=torch.float64),
        torch.empty(N_ZONES, n, dtype=torch.float64),
    )
    for start in range(0, n, steps_per_day):
        test = torch.zeros(n, dtype=torch.bool)
        test[start : start + steps_per_day] = True
        fold = GPDynamics(
            gp.x_raw[:, ~test], gp.y_raw[:, ~test], gp.hyper, gp.standardizer, gp.target
        )
        mean, var = fold.predict_exact(gp.x_raw[:, test])
        errors[:, test] = (mean - gp.y_raw[:, test]).abs()
        sigmas[:, test] = var.sqrt()
    return errors, sigmas


def _initial_hyper(config: CLUEConfig) -> tuple[KernelHyperparameters, Any, int]:
    """(hyperparameters, standardizer or None, iterations) for the configured prior."""
    if config.prior == "scratch":
        return KernelHyperparameters(full=config.kernel == "full"), None, config.scratch_iterations
    from agents.clue.meta_kernel import load_prior

    hyper, standardizer = load_prior(None if config.prior == "meta" else Path(config.prior))
    if hyper.full != (config.kernel == "full"):
        raise ValueError(
            f"the prior {config.prior!r} has a {'full' if hyper.full else 'ard'} "
            f"kernel but the config asks for {config.kernel!r}; set kernel= to "
            "match or regenerate the prior"
        )
    return hyper, standardizer, config.finetune_iterations


class CLUEAgent(PlanningAgent):
    """CLUE (or CLUE w/o CB) for the five-zone env; see the module docstring.

    Args:
        gp: the fitted GP dynamics model.
        power: the planning reward's power model.
        epsilon: the first-step σ threshold per zone ``(5,)`` (°C), or one for all.
        config: the agent's config.
        forecast_steps: F of the env's observations.
        reward_mode: the env's reward mode.
    """

    def __init__(
        self,
        gp: GPDynamics,
        power: EffortPowerModel,
        epsilon: float | np.ndarray,
        config: CLUEConfig,
        forecast_steps: int = 20,
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
    ) -> None:
        self.gp, self.config = gp, config
        self.epsilon = np.broadcast_to(np.asarray(epsilon, dtype=np.float64), (N_ZONES,)).copy()
        self.posterior = PlanningPosterior(gp, inducing=config.inducing, device=config.device)
        if config.confidence:  # the filter's decisions stay exact, most rows skip the K·n² term
            self.posterior.certify = torch.as_tensor(
                self.epsilon, dtype=self.posterior.dtype, device=self.posterior.device
            )
        super().__init__(
            self.posterior,
            power,
            self.epsilon if config.confidence else None,
            config.mppi,
            forecast_steps,
            reward_mode,
            shared_setpoints,
            config.seed,
            config.device,
            config.comfort_margin,
        )

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dataset(
        cls,
        data: Any,
        config: CLUEConfig = CLUEConfig(),
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        progress: bool = False,
    ) -> Self:
        """Fit a CLUE agent on a :class:`agents.data.Dataset` (the target building's history)."""
        x, y = transitions(
            data.observations, data.actions, data.next_zone_temperature, data.forecast_steps
        )
        hyper, standardizer, iterations = _initial_hyper(config)
        gp = GPDynamics(x, y, hyper, standardizer)
        gp.learn_kernel(
            iterations,
            lr=config.learning_rate,
            loss=config.loss,
            seed=config.seed,
            progress=progress,
        )
        errors, sigmas = heldout_day_predictions(gp)
        epsilon = np.array(
            [
                translate_threshold(sigmas[z].numpy(), errors[z].numpy(), config.e_star).epsilon
                for z in range(N_ZONES)
            ]
        )
        temps = observation_layout(data.forecast_steps).get(data.observations, "zone_temperature")
        outdoor = observation_layout(data.forecast_steps).get(
            data.observations, "outdoor_temperature"
        )
        power = EffortPowerModel.fit(temps, data.actions, outdoor, data.power_w)
        return cls(gp, power, epsilon, config, data.forecast_steps, reward_mode, shared_setpoints)

    @classmethod
    def for_env(cls, env: Any, config: CLUEConfig = CLUEConfig(), progress: bool = False) -> Self:
        """Collect ``config.days`` of history before ``env``'s period and fit the agent."""
        from agents.data import collect, env_period

        base = env.unwrapped
        data = collect(
            env,
            days=config.days,
            before=env_period(env),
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
        )

    def threshold_table(self, e_stars: tuple[float, ...] = PAPER_E_STARS) -> Any:
        """The paper's Table 3 for this agent's history: e* → ε, accuracy, precision, recall
        of ``σ > ε`` as a detector of ``|error| > e*`` on held-out days, pooled over zones."""
        errors, sigmas = heldout_day_predictions(self.gp)
        return threshold_table(sigmas.numpy(), errors.numpy(), e_stars)

    # -- persistence --------------------------------------------------------------------
    def save(self, path: str | PathLike[str]) -> None:
        """Write the fitted agent (tensors and JSON config; loads with ``weights_only``)."""
        torch.save(
            {
                "format": FORMAT,
                "config": json.dumps(dataclasses.asdict(self.config)),
                "reward_mode": self.reward_mode,
                "forecast_steps": self.forecast_steps,
                "shared_setpoints": self.shared_setpoints,
                "epsilon": torch.as_tensor(self.epsilon),
                "hyper": self.gp.hyper.state_dict(),
                "standardizer": self.gp.standardizer.state_dict(),
                "x": self.gp.x_raw,
                "y": self.gp.y_raw,
                "power": self.power.state_dict(),
            },
            Path(path),
        )

    @classmethod
    def load(cls, path: str | PathLike[str]) -> Self:
        """Read an agent written by :meth:`save`."""
        from agents.features import Standardizer

        blob = load_checkpoint(path, FORMAT, "CLUE agent", "CLUEAgent.save(path)")
        config = CLUEConfig(**json.loads(blob["config"]))
        hyper = KernelHyperparameters(full=config.kernel == "full").double()
        hyper.load_state_dict(blob["hyper"])
        gp = GPDynamics(
            blob["x"], blob["y"], hyper, Standardizer.from_state_dict(blob["standardizer"])
        )
        return cls(
            gp,
            EffortPowerModel.from_state_dict(blob["power"]),
            blob["epsilon"].numpy(),
            config,
            blob["forecast_steps"],
            blob["reward_mode"],
            blob["shared_setpoints"],
        )

    def __repr__(self) -> str:
        return (
            f"CLUEAgent(confidence={self.config.confidence}, epsilon={self.epsilon.round(3)}, "
            f"n={self.gp.n}, prior={self.config.prior!r})"
        )
