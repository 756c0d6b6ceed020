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
4. the power model of the planning reward (:func:`agents.planning.reward.fit_power_model`).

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
from collections import deque
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, ClassVar, Self

import numpy as np
import torch

from agents.clue.error_model import OneStepErrorModel, data_features, error_features
from agents.clue.gp import GPDynamics, KernelHyperparameters
from agents.clue.posterior import DEFAULT_INDUCING, PlanningPosterior
from agents.clue.threshold import PAPER_E_STARS, RULES, threshold_table, translate_threshold
from agents.data import HistoryFields
from agents.features import transitions
from agents.planning.agent import PlanningAgent, load_checkpoint
from agents.planning.mppi import PlannerFields, check_device
from agents.planning.reward import (
    PowerModel,
    fit_power_model,
    power_model_from_state,
    power_model_state,
)
from agents.planning.sensor_check import DETECTION_STEPS
from envs import N_ZONES
from envs.rules import STEPS_PER_DAY

FORMAT = "clue-gym/clue-agent/1"
FLAG_SIGMAS = ("gp", "gp+error")


@dataclass(frozen=True)
class CLUEConfig(HistoryFields, PlannerFields):
    """Everything that defines a CLUE agent (the paper's settings by default)."""

    days: int = 7
    """Days of the target building's history (just before the evaluated period)."""
    confidence: bool = True
    """Use the first-step filter and the fallback (False: the paper's "CLUE w/o CB")."""
    e_star: float = 1.0
    """e*, the acceptable one-step model error (°C) translated into ε. Chosen with
    ``comfort_margin`` on the tuning set (``leaderboard/suites/tuning.yaml``, February and
    August weeks; never January or July): mean occupied violation rate 7.1 / 7.5 / 7.7 / 7.1 %
    at e* = 0.5 / 0.8 / 1.0 / 1.5 with mean energy 0.956 / 0.952 / 0.955 / 0.953 of the
    schedule's (margin 0.5); the rule fixed before the run (lowest violation rate at mean
    energy ≤ 0.95) picked e* = 1.0 with margin 0.25 (7.7 %, 0.941). The flag's quality at
    the paper's e* = 0.5 is reported for every fit (Table 3)."""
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
    online: bool = True
    """Add each executed transition to the data D_B (False: the model fitted on the history
    stays fixed, "clue-static")."""
    max_points: int = 28 * STEPS_PER_DAY
    """The bound on D_B per zone (28 days of 15-minute steps, 2,688 points; chosen on the
    tuning set, ``leaderboard/suites/online_data.yaml``, over 7 and 14); see
    :func:`agents.clue.online.bounded_indices`."""
    refit_every: int = STEPS_PER_DAY
    """Online steps between re-fine-tunes of the kernel (and re-translations of ε): a day."""
    refit_iterations: int = 50
    """Adam steps of each re-fine-tune, from the current hyperparameters."""
    keep_informative: int = STEPS_PER_DAY
    """Of the points a trim drops, the most informative kept (pivoted Cholesky order)."""
    flag_sigma: str = "gp+error"
    """The σ the filter compares with ε: "gp" (the GP's latent σ, the paper's) or
    "gp+error" (with the one-step error model, :mod:`agents.clue.error_model`)."""
    translation: str = "recall@accuracy"
    """How e* becomes ε: "accuracy" (Eq. 11 as stated) or "recall@accuracy" (the most
    cautious ε whose accuracy is at least ``min_accuracy``; :mod:`agents.clue.threshold`)."""
    min_accuracy: float = 0.9
    """The accuracy floor of the "recall@accuracy" translation."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_device(self.device)
        if self.kernel not in ("full", "ard"):
            raise ValueError(f"kernel must be 'full' or 'ard', got {self.kernel!r}")
        if self.loss not in ("mse", "mll"):
            raise ValueError(f"loss must be 'mse' or 'mll', got {self.loss!r}")
        if self.flag_sigma not in FLAG_SIGMAS:
            raise ValueError(f"flag_sigma must be one of {FLAG_SIGMAS}, got {self.flag_sigma!r}")
        if self.translation not in RULES:
            raise ValueError(f"translation must be one of {RULES}, got {self.translation!r}")
        if not 0 < self.min_accuracy <= 1:
            raise ValueError(f"min_accuracy must be in (0, 1], got {self.min_accuracy}")
        if self.e_star <= 0:
            raise ValueError(f"e_star must be > 0 °C, got {self.e_star}")
        if self.inducing < 1 or self.finetune_iterations < 0 or self.scratch_iterations < 0:
            raise ValueError(
                "inducing must be >= 1, finetune_iterations and scratch_iterations >= 0; got "
                f"{self.inducing}, {self.finetune_iterations}, {self.scratch_iterations}"
            )
        if not self.learning_rate > 0:
            raise ValueError(f"learning_rate must be > 0, got {self.learning_rate}")
        if self.days < 2:
            raise ValueError(
                f"days must be >= 2 (threshold translation holds out days), got {self.days}"
            )
        if self.refit_every < 1 or self.refit_iterations < 0 or self.keep_informative < 0:
            raise ValueError(
                "refit_every must be >= 1, refit_iterations and keep_informative >= 0; got "
                f"{self.refit_every}, {self.refit_iterations}, {self.keep_informative}"
            )
        if self.max_points < self.refit_every + self.keep_informative + 2 * STEPS_PER_DAY:
            raise ValueError(
                f"max_points ({self.max_points}) must leave room for a day's growth "
                f"(refit_every {self.refit_every}), the kept informative points "
                f"({self.keep_informative}) and two days of recent data "
                f"({2 * STEPS_PER_DAY}); raise max_points"
            )


@dataclass(frozen=True)
class CLUEStaticConfig(CLUEConfig):
    """The config of ``clue-static``: CLUE's, with the model fitted once (``online`` False,
    fixed: the agent is defined by it; ``clue`` is the online one)."""

    online: bool = False
    """Fixed at False: the model fitted on the history stays as it is."""
    FIXED: ClassVar[tuple[str, ...]] = ("online",)
    """Fields the agent is defined by: not settable, and not a setting a result differs in."""
    INERT: ClassVar[tuple[str, ...]] = (
        "max_points",
        "refit_every",
        "refit_iterations",
        "keep_informative",
    )
    """Fields of online learning, which this agent never reads: a result does not differ in
    them, so a change of their defaults leaves its records current."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.online:
            raise ValueError("clue-static never learns online; online=True is the agent clue")


@dataclass(frozen=True)
class CLUENoCBConfig(CLUEConfig):
    """The config of ``clue-no-cb`` (the paper's "CLUE w/o CB"): CLUE's, without the
    confidence filter and fallback (``confidence`` False, fixed)."""

    confidence: bool = False
    """Fixed at False: every sampled sequence is scored; no fallback."""
    FIXED: ClassVar[tuple[str, ...]] = ("confidence",)
    """Fields the agent is defined by: not settable, and not a setting a result differs in."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.confidence:
            raise ValueError(
                "clue-no-cb runs without the confidence filter; confidence=True is the agent clue"
            )


def heldout_day_predictions(
    gp: GPDynamics, steps_per_day: int = STEPS_PER_DAY
) -> tuple[torch.Tensor, torch.Tensor]:
    """Each day of the history predicted by the GP conditioned on the other days.

    Exact, from one Cholesky factorisation: with ``P = (K + σ_n²I)⁻¹`` and ``α = P(y − m)``,
    the prediction of a held-out block B from the rest is ``y_B − (P_BB)⁻¹α_B`` with noisy
    covariance ``(P_BB)⁻¹`` (the block form of Rasmussen & Williams' leave-one-out identity,
    §5.4.2), so the latent variance is its diagonal less σ_n². One O(n³) inverse and a small
    solve per day, instead of a factorisation per day.

    Returns:
        ``abs_error (5, n)`` °C and ``sigma (5, n)`` latent std °C.
    """
    n, h, s = gp.n, gp.hyper, gp.standardizer
    with torch.no_grad():
        noise = h.noise.detach()
        k = h.covariance(gp.x, gp.x).detach() + noise[:, None, None] * torch.eye(
            n, dtype=gp.x.dtype
        )
        precision = torch.cholesky_inverse(torch.linalg.cholesky(k))
        resid = gp.y - h.prior_mean().detach()[:, None]
        alpha = (precision @ resid.unsqueeze(-1)).squeeze(-1)
        mean = torch.empty_like(resid)
        var = torch.empty_like(resid)
        for start in range(0, n, steps_per_day):
            block = slice(start, min(start + steps_per_day, n))
            cov = torch.cholesky_inverse(torch.linalg.cholesky(precision[:, block, block]))
            mean[:, block] = resid[:, block] - (cov @ alpha[:, block].unsqueeze(-1)).squeeze(-1)
            var[:, block] = cov.diagonal(dim1=-2, dim2=-1) - noise[:, None]
        mean = (mean + h.prior_mean().detach()[:, None]) * s.y_std[:, None] + s.y_mean[:, None]
        errors = (mean - gp.y_raw).abs()
        sigmas = var.clamp_min(0.0).sqrt() * s.y_std[:, None]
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


def flag_samples(
    gp: GPDynamics, config: CLUEConfig
) -> tuple[torch.Tensor, torch.Tensor, OneStepErrorModel | None]:
    """What ε is translated on: held-out-day errors ``(5, n)`` °C, the flag's σ ``(5, n)``
    on them (the GP's, or with the error model cross-fitted by day), and the error model
    fitted on all of D_B (None for ``flag_sigma="gp"``)."""
    errors, sigmas = heldout_day_predictions(gp)
    if config.flag_sigma == "gp":
        return errors, sigmas, None
    features = data_features(gp.x_raw, errors)
    held_out = OneStepErrorModel.cross_fitted(features, errors, STEPS_PER_DAY)
    return errors, (sigmas.square() + held_out).sqrt(), OneStepErrorModel.fit(features, errors)


def zone_epsilons(sigma: np.ndarray, abs_error: np.ndarray, config: CLUEConfig) -> np.ndarray:
    """ε per zone ``(5,)``: ``config``'s translation of e* on each zone's ``(5, n)`` σ and
    absolute errors."""
    return np.array(
        [
            translate_threshold(
                sigma[z], abs_error[z], config.e_star, config.translation, config.min_accuracy
            ).epsilon
            for z in range(N_ZONES)
        ]
    )


def zone_thresholds(
    gp: GPDynamics, config: CLUEConfig
) -> tuple[np.ndarray, np.ndarray, OneStepErrorModel | None]:
    """ε per zone (``config.translation`` of e* on held-out days of ``gp``'s data), each
    zone's held-out one-step RMS error (°C, the error model's start-of-episode context), and the
    filter's error model (:func:`flag_samples`).

    Returns:
        ``epsilon (5,)``, ``rms_error (5,)``, the error model or None.
    """
    errors, sigmas, model = flag_samples(gp, config)
    epsilon = zone_epsilons(sigmas.numpy(), errors.numpy(), config)
    return epsilon, errors.square().mean(-1).sqrt().numpy(), model


class CLUEAgent(PlanningAgent):
    """CLUE (or CLUE w/o CB) for the five-zone env; see the module docstring.

    Args:
        gp: the fitted GP dynamics model (its data are D_B as it starts).
        power: the planning reward's power model.
        epsilon: the first-step σ threshold per zone ``(5,)`` (°C), or one for all.
        config: the agent's config.
        forecast_steps: F of the env's observations.
        reward_mode: the env's reward mode.
        shared_setpoints: act with 2 values.
        rms_error: ``(5,)`` held-out one-step RMS error per zone, °C (the error model's "last
            error" at an episode's start); None: 0.
        error_model: the filter's one-step error model (None: the GP's σ alone).
        hemisphere: the comfort band's seasons, the env's (:class:`PlanningAgent`).
    """

    def __init__(
        self,
        gp: GPDynamics,
        power: PowerModel,
        epsilon: float | np.ndarray,
        config: CLUEConfig,
        forecast_steps: int = 20,
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        rms_error: np.ndarray | None = None,
        error_model: OneStepErrorModel | None = None,
        *,
        hemisphere: str = "north",
    ) -> None:
        self.config = config
        #: each zone's last realised one-step error ``(5,)`` °C: the error model's context
        self._previous_error = torch.zeros(N_ZONES, dtype=torch.float64)
        self._install(gp, epsilon, error_model)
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
            config.fallback,
            config.band_sample,
            hemisphere=hemisphere,
            margin_sigmas=config.margin_sigmas,
        )
        #: held-out one-step RMS error per zone, °C (refreshed at each re-fine-tune)
        self.rms_error = np.zeros(N_ZONES) if rms_error is None else np.asarray(rms_error, float)
        self.start_episode()
        #: D_B in time order (raw inputs ``(5, n, 8)``, targets ``(5, n)``); the posterior
        #: conditions on all of it
        self.data_x, self.data_y = gp.x_raw, gp.y_raw
        #: online transitions added, re-fine-tunes done, transitions skipped (bad readings)
        self.added, self.refits, self.skipped = 0, 0, 0
        #: transitions ``(x, y)`` waiting for the sensor check before they join D_B
        self._held_back: deque[tuple[torch.Tensor, torch.Tensor]] = deque()
        self._since_refit = 0

    def _install(
        self, gp: GPDynamics, epsilon: float | np.ndarray, error_model: OneStepErrorModel | None
    ) -> None:
        """Plan with ``gp``, the threshold ``epsilon`` and ``error_model`` from now on."""
        config = self.config
        self.gp, self.error_model = gp, error_model
        self.epsilon = np.broadcast_to(np.asarray(epsilon, dtype=np.float64), (N_ZONES,)).copy()
        self.posterior = PlanningPosterior(
            gp,
            inducing=config.inducing,
            device=config.device,
            capacity=config.max_points if config.online else None,
        )
        if config.confidence:  # the filter's decisions stay exact, most rows skip the K·n² term
            self.posterior.certify = torch.as_tensor(
                self.epsilon, dtype=self.posterior.dtype, device=self.posterior.device
            )
        if error_model is not None:
            self.posterior.first_step_noise = self._error_variance
        self.model = self.posterior
        self.threshold = self.epsilon.copy() if config.confidence else None

    def _error_variance(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """r² ``(5, K)`` °C² of the error model for first steps ``state (K, 5)``, ``action
        (K, 10)`` in the current context."""
        assert self.error_model is not None
        last = self._previous_error.to(action.dtype).to(action.device).expand_as(state)
        features = error_features(state, action[:, :N_ZONES], action[:, N_ZONES:], last)
        return self.error_model.variance(features.movedim(1, 0))

    def start_episode(self) -> None:
        """A new episode: each zone's "last error" is its typical one (held-out RMS)."""
        self._previous_error = torch.as_tensor(self.rms_error, dtype=torch.float64)

    # -- learning online ----------------------------------------------------------------
    def learn(
        self,
        observation: np.ndarray,
        action: np.ndarray,
        next_observation: np.ndarray,
        predicted: np.ndarray,
        predicted_sigma: np.ndarray,
    ) -> None:
        """Online CLUE: the executed transition joins D_B (skipped when a reading at either end
        is not finite, is outside the observation space, or comes from a distrusted zone,
        since a bad reading would teach the model wrong physics); every ``refit_every``
        additions the kernel is re-fine-tuned and ε re-translated (:meth:`refit`).

        A transition joins D_B only after its zones have passed the sensor check for
        :data:`~agents.planning.sensor_check.DETECTION_STEPS` more steps: it waits in a queue,
        and a distrust drops the queue with it. Learned at once, a stuck sensor's first
        readings would teach the model that the zone does not move under those setpoints, and
        the check compares the readings with that model."""
        realised = self.layout.get(next_observation, "zone_temperature")
        error = np.abs(realised - np.asarray(predicted, dtype=np.float64))
        last = np.where(np.isfinite(error), error, self.rms_error)
        self._previous_error = torch.as_tensor(last, dtype=torch.float64)
        if not self.config.online:
            return
        rows = np.stack([observation, next_observation])
        temps = self.layout.get(rows, "zone_temperature")
        distrusted = np.asarray(getattr(self, "distrusted", np.zeros(N_ZONES, bool)))
        if not np.all(np.isfinite(rows)) or np.any(
            (temps < self._temp_low) | (temps > self._temp_high)
        ):
            self.skipped += 1
            return
        if distrusted.any():  # what was held back may be the fault's start: dropped with it
            self.skipped += 1 + len(self._held_back)
            self._held_back.clear()
            return
        self._held_back.append(
            transitions(observation[None], np.asarray(action)[None], temps[1:], self.forecast_steps)
        )
        if len(self._held_back) <= DETECTION_STEPS:
            return
        x, y = self._held_back.popleft()
        self.data_x = torch.cat([self.data_x, x], dim=1)
        self.data_y = torch.cat([self.data_y, y], dim=1)
        self.added += 1
        self._since_refit += 1
        if (
            self._since_refit >= self.config.refit_every
            or self.posterior.n >= self.posterior.capacity
        ):
            self.refit()
        else:
            self.posterior.append(x[:, 0], y[:, 0])

    def refit(self) -> None:
        """Trim D_B to its bound (:func:`agents.clue.online.bounded_indices`), re-fine-tune the
        kernel from the current hyperparameters (``refit_iterations`` Adam steps on the same
        loss), re-translate ε on held-out days of the trimmed D_B, and plan with the result."""
        import copy

        from agents.clue.online import bounded_indices

        c = self.config
        x_std = self.gp.standardizer.inputs(self.data_x)
        keep = bounded_indices(
            self.gp.hyper, x_std, c.max_points - c.refit_every, c.keep_informative
        )
        self.data_x, self.data_y = self.data_x[:, keep], self.data_y[:, keep]
        gp = GPDynamics(
            self.data_x,
            self.data_y,
            copy.deepcopy(self.gp.hyper),
            self.gp.standardizer,
            self.gp.target,
        )
        self.refits += 1
        if c.refit_iterations:
            gp.learn_kernel(
                c.refit_iterations,
                lr=c.learning_rate,
                loss=c.loss,
                seed=c.seed * 1_000_003 + self.refits,
            )
        epsilon, rms, error_model = zone_thresholds(gp, c)
        self._install(gp, epsilon, error_model)
        self.rms_error = rms
        self._since_refit = 0

    def decision_extras(self) -> dict[str, Any]:
        """``e_star`` (°C), ``dataset_points`` (D_B's size after this step's addition) and
        ``refits`` (re-fine-tunes so far) for ``last_decision``."""
        return {
            "e_star": float(self.config.e_star),
            "dataset_points": int(self.posterior.n),
            "refits": int(self.refits),
        }

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dataset(
        cls,
        data: Any,
        config: CLUEConfig = CLUEConfig(),
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        progress: bool = False,
        hemisphere: str = "north",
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
        epsilon, rms, error_model = zone_thresholds(gp, config)
        power = fit_power_model(config.power_model, data)
        return cls(
            gp,
            power,
            epsilon,
            config,
            data.forecast_steps,
            reward_mode,
            shared_setpoints,
            rms,
            error_model,
            hemisphere=hemisphere,
        )

    @classmethod
    def for_env(cls, env: Any, config: CLUEConfig = CLUEConfig(), progress: bool = False) -> Self:
        """Collect ``config.days`` of history before ``env``'s period and fit the agent."""
        from agents.data import collect, env_period, history_env

        base = env.unwrapped
        data = collect(
            history_env(env, config.history_world),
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
            getattr(base, "hemisphere", "north"),
        )

    def threshold_table(
        self, e_stars: tuple[float, ...] = PAPER_E_STARS, paper: bool = False
    ) -> Any:
        """The paper's Table 3 for this agent's data: e* → ε, accuracy, precision, recall of
        ``σ > ε`` as a detector of ``|error| > e*`` on held-out days, pooled over zones; with
        this agent's flag σ and translation, or (``paper=True``) the GP's σ and Eq. 11."""
        config = self.config
        if paper:
            config = dataclasses.replace(config, flag_sigma="gp", translation="accuracy")
        errors, sigmas, _ = flag_samples(self.gp, config)
        return threshold_table(
            sigmas.numpy(), errors.numpy(), e_stars, config.translation, config.min_accuracy
        )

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
                "hemisphere": self.hemisphere,
                "epsilon": torch.as_tensor(self.epsilon),
                "hyper": self.gp.hyper.state_dict(),
                "standardizer": self.gp.standardizer.state_dict(),
                "x": self.data_x,
                "y": self.data_y,
                "rms_error": torch.as_tensor(self.rms_error),
                "error_weights": None if self.error_model is None else self.error_model.weights,
                "power": power_model_state(self.power),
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
            power_model_from_state(blob["power"]),
            blob["epsilon"].numpy(),
            config,
            blob["forecast_steps"],
            blob["reward_mode"],
            blob["shared_setpoints"],
            blob["rms_error"].numpy() if "rms_error" in blob else None,
            None if blob.get("error_weights") is None else OneStepErrorModel(blob["error_weights"]),
            hemisphere=blob.get("hemisphere", "north"),  # files before it: the north's band
        )

    def __repr__(self) -> str:
        return (
            f"CLUEAgent(confidence={self.config.confidence}, epsilon={self.epsilon.round(3)}, "
            f"n={self.posterior.n}, online={self.config.online}, prior={self.config.prior!r})"
        )
