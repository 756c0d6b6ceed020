"""The paper's Table 2: one-step model error and how well each model's uncertainty flags it.

For one city and month, three models learn the same history — the ``train_steps`` steps
(default 2,000 ≈ 20.8 days) just before the month, recorded like every agent's history
(:func:`agents.data.collect`: the building's schedule with operator overrides):

* **DE**: the deep ensemble of DE-MBRL (:mod:`agents.de_mbrl.ensemble`), σ² the ensemble
  variance;
* **GP**: kernel learning from the default initialisation (800 Adam steps), standardised on
  the history itself;
* **GP-M**: the shipped meta-learned prior (:func:`agents.clue.meta_kernel.load_prior`)
  fine-tuned for 200 Adam steps (CLUE's model).

Each model's flag is ``σ > ε`` per zone, with ε from :func:`agents.clue.threshold.
translate_threshold` at e* = ``error_threshold`` (1 °C) on *held-out* predictions of the
history, never on its own fit: for the GPs each day predicted from the other days with the
learned kernel (:func:`agents.clue.agent.heldout_day_predictions`); for DE an ensemble
trained on the other ``folds`` contiguous blocks of days predicts each block (an ensemble
that has seen a point reports little error and little spread there). The models are then
evaluated on the ``eval_days`` days from the month's first day (recorded with another seed of
overrides, so the test data hold setpoints the history did not): one-step mean absolute
error, and the flag's accuracy, precision and recall as a detector of ``|error| > e*``, pooled
over zones and steps. Repeated over ``seeds`` (each seed redraws both histories' overrides and
the models' own randomness); :func:`uncertainty_comparison` reports mean ± std.

Cost at the defaults, per seed: DE six trainings of 150 epochs on ≤ 2,000 steps, the GPs
their kernel learning plus 21 held-out exact solves each; about minutes on one CPU thread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import torch

from agents.data import Dataset, collect
from agents.features import transitions
from envs import N_ZONES, parse_period
from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY

__all__ = [
    "MODELS",
    "ComparisonConfig",
    "flag_scores",
    "uncertainty_comparison",
    "uncertainty_runs",
]

MODELS = ("DE", "GP", "GP-M")
_STEPS_PER_DAY = STEPS_PER_DAY
_METRICS = ("mae", "accuracy", "precision", "recall")


@dataclass(frozen=True)
class ComparisonConfig:
    """The Table 2 experiment (the paper's settings by default)."""

    train_steps: int = 2000
    """Steps of history just before the month (2,000 ≈ 20.8 days)."""
    eval_days: int = 30
    """Days evaluated from the month's first day."""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """Repetitions."""
    error_threshold: float = 1.0
    """e*, °C: an error above it is "large", the event the flag should detect."""
    models: tuple[str, ...] = MODELS
    """Which of DE, GP, GP-M to run."""
    scratch_iterations: int = 800
    """GP: Adam steps of kernel learning from scratch."""
    finetune_iterations: int = 200
    """GP-M: Adam steps of fine-tuning from the meta prior."""
    gp_learning_rate: float = 1e-2
    """Adam learning rate of kernel learning."""
    gp_loss: str = "mse"
    """Kernel-learning loss, as CLUE's default."""
    members: int = 5
    """DE: M."""
    hidden: tuple[int, ...] = (64, 64)
    """DE: hidden widths (DE-MBRL's default)."""
    epochs: int = 150
    """DE: training epochs."""
    folds: int = 5
    """DE: contiguous blocks of days for the held-out predictions that set ε."""

    def __post_init__(self) -> None:
        bad = sorted(set(self.models) - set(MODELS))
        if bad:
            raise ValueError(f"unknown models {bad}; choose from {MODELS}")
        if self.train_steps < 2 * _STEPS_PER_DAY or self.folds < 2 or self.eval_days < 1:
            raise ValueError(
                "need train_steps >= 192 (two days to hold one out), folds >= 2 and eval_days >= 1"
            )
        object.__setattr__(self, "seeds", tuple(int(s) for s in self.seeds))
        object.__setattr__(self, "models", tuple(self.models))
        object.__setattr__(self, "hidden", tuple(int(h) for h in self.hidden))


def flag_scores(
    sigma: np.ndarray, abs_error: np.ndarray, epsilon: np.ndarray, e_star: float
) -> dict[str, float]:
    """MAE and the flag ``σ > ε`` as a detector of ``|error| > e*``.

    Args:
        sigma: ``(5, n)`` predicted std, °C.
        abs_error: ``(5, n)`` absolute one-step errors, °C.
        epsilon: ``(5,)`` per-zone thresholds.
        e_star: the large-error threshold, °C.

    Returns:
        ``mae``, ``accuracy``, ``precision`` (NaN if nothing flagged), ``recall`` (NaN if no
        large error), pooled over zones and steps.
    """
    flag = sigma > np.asarray(epsilon)[:, None]
    large = abs_error > e_star
    tp = int((flag & large).sum())
    return {
        "mae": float(abs_error.mean()),
        "accuracy": float((flag == large).mean()),
        "precision": tp / int(flag.sum()) if flag.any() else math.nan,
        "recall": tp / int(large.sum()) if large.any() else math.nan,
    }


def _epsilon(sigma: np.ndarray, abs_error: np.ndarray, e_star: float) -> np.ndarray:
    from agents.clue.threshold import translate_threshold

    return np.array(
        [translate_threshold(sigma[z], abs_error[z], e_star).epsilon for z in range(N_ZONES)]
    )


def _gp(name: str, x: torch.Tensor, y: torch.Tensor, config: ComparisonConfig, seed: int):
    """(heldout σ, heldout |error|, predict(x) -> (mean, σ)) of GP or GP-M."""
    from agents.clue.agent import heldout_day_predictions
    from agents.clue.gp import GPDynamics, KernelHyperparameters
    from agents.clue.meta_kernel import load_prior

    if name == "GP":
        hyper, standardizer, iterations = (
            KernelHyperparameters(full=True),
            None,
            config.scratch_iterations,
        )
    else:
        (hyper, standardizer), iterations = load_prior(), config.finetune_iterations
    gp = GPDynamics(x, y, hyper, standardizer)
    gp.learn_kernel(iterations, lr=config.gp_learning_rate, loss=config.gp_loss, seed=seed)
    errors, sigmas = heldout_day_predictions(gp)

    def predict(x_test: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        mean, var = gp.predict_exact(x_test)
        return mean.numpy(), var.sqrt().numpy()

    return sigmas.numpy(), errors.numpy(), predict


def _de(x: torch.Tensor, y: torch.Tensor, config: ComparisonConfig, seed: int):
    """(heldout σ, heldout |error|, predict(x) -> (mean, σ)) of the deep ensemble."""
    from agents.de_mbrl.agent import DEMBRLConfig, fit_ensemble

    de = DEMBRLConfig(members=config.members, hidden=config.hidden, epochs=config.epochs, seed=seed)
    n = x.shape[1]
    days = np.arange(n) // _STEPS_PER_DAY
    fold_of = days * config.folds // (days[-1] + 1)  # contiguous blocks of whole days
    sigma, error = np.empty((N_ZONES, n)), np.empty((N_ZONES, n))
    for f in range(config.folds):
        test = torch.as_tensor(fold_of == f)
        model = fit_ensemble(x[:, ~test], y[:, ~test], de)
        mean, var = model.predict_change(x[:, test])
        sigma[:, test.numpy()] = var.sqrt().cpu().numpy()
        error[:, test.numpy()] = (mean.cpu().double() - y[:, test]).abs().numpy()
    model = fit_ensemble(x, y, de)

    def predict(x_test: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        mean, var = model.predict_change(x_test)
        return mean.cpu().double().numpy(), var.sqrt().cpu().double().numpy()

    return sigma, error, predict


def _histories(
    city: str, month: str, config: ComparisonConfig, seed: int
) -> tuple[Dataset, Dataset]:
    """(the ``train_steps`` before the month, the ``eval_days`` from its first day)."""
    days = math.ceil(config.train_steps / _STEPS_PER_DAY)
    train = collect(city, days=days, before=month, seed=seed)
    start_day = parse_period(month)[0] // _STEPS_PER_DAY  # 0-based day of the year
    after = (start_day + config.eval_days) % DAYS_PER_YEAR + 1  # the day after the evaluated days
    test = collect(city, days=config.eval_days, before=(after, 1), seed=1000 + seed)
    keep = slice(len(train) - config.train_steps, None)
    train = Dataset(
        train.observations[keep],
        train.actions[keep],
        train.next_zone_temperature[keep],
        train.power_w[keep],
        train.reward[keep],
        train.forecast_steps,
        train.provenance,
    )
    return train, test


def uncertainty_runs(
    city: str, month: str, config: ComparisonConfig = ComparisonConfig(), progress: bool = False
) -> pd.DataFrame:
    """One row per (seed, model): ``city, month, seed, model, epsilon_mean, mae, accuracy,
    precision, recall, n``."""
    from tqdm.auto import tqdm

    rows = []
    for seed in tqdm(config.seeds, desc="uncertainty comparison", disable=not progress):
        torch.manual_seed(seed)
        train, test = _histories(city, month, config, seed)
        x, y = transitions(
            train.observations, train.actions, train.next_zone_temperature, train.forecast_steps
        )
        x_test, y_test = transitions(
            test.observations, test.actions, test.next_zone_temperature, test.forecast_steps
        )
        for name in config.models:
            held_sigma, held_error, predict = (
                _de(x, y, config, seed) if name == "DE" else _gp(name, x, y, config, seed)
            )
            eps = _epsilon(held_sigma, held_error, config.error_threshold)
            mean, sigma = predict(x_test)
            scores = flag_scores(sigma, np.abs(mean - y_test.numpy()), eps, config.error_threshold)
            rows.append(
                {
                    "city": city,
                    "month": month,
                    "seed": seed,
                    "model": name,
                    "epsilon_mean": float(eps.mean()),
                    **scores,
                    "n": int(sigma.size),
                }
            )
    return pd.DataFrame(rows)


def uncertainty_comparison(
    city: str, month: str, config: ComparisonConfig = ComparisonConfig(), progress: bool = False
) -> pd.DataFrame:
    """The paper's Table 2 for one city-month: mean ± std over seeds, one row per model.

    Args:
        city: a city key of ``envs.CITIES`` (``"Pittsburgh"``).
        month: ``"jan"`` … ``"dec"``.
        config: the experiment's settings.
        progress: show a tqdm bar over seeds.

    Returns:
        Columns ``model, mae_mean, mae_std, accuracy_mean, accuracy_std, precision_mean,
        precision_std, recall_mean, recall_std, epsilon_mean, seeds`` (std with ``ddof=0``).
    """
    runs = uncertainty_runs(city, month, config, progress)
    names = list(dict.fromkeys(runs["model"]))  # the configured order
    grouped = runs.groupby("model")
    out = pd.DataFrame({"model": names})
    for metric in _METRICS:
        out[f"{metric}_mean"] = grouped[metric].mean().reindex(names).to_numpy()
        out[f"{metric}_std"] = grouped[metric].std(ddof=0).reindex(names).to_numpy()
    out["epsilon_mean"] = grouped["epsilon_mean"].mean().reindex(names).to_numpy()
    out["seeds"] = grouped["seed"].count().reindex(names).to_numpy()
    return out


def main(argv: list[str] | None = None) -> None:
    """``python -m agents.uncertainty_comparison --city Pittsburgh --month jan``: print the
    Table 2 frame and its run time (and write it as CSV with ``--out``)."""
    import argparse
    import time

    p = argparse.ArgumentParser(description="The paper's Table 2 for one city-month.")
    p.add_argument("--city", default="Pittsburgh")
    p.add_argument("--month", default="jan")
    p.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument("--out", default=None, help="CSV path for the frame")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    config = ComparisonConfig(seeds=tuple(range(args.seeds)))
    t0 = time.perf_counter()
    frame = uncertainty_comparison(args.city, args.month, config, progress=True)
    elapsed = time.perf_counter() - t0
    print(
        f"Table 2, {args.city} {args.month}: {config.train_steps} training steps, "
        f"{config.eval_days} evaluation days, e* = {config.error_threshold} °C, "
        f"{len(config.seeds)} seeds, {elapsed:.0f} s on {args.threads} thread(s)"
    )
    print(frame.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.out:
        frame.to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
