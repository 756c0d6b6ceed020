"""How well CLUE's filter catches large one-step errors: ``python -m agents.clue.flag_bench``.

For each city and period: the ``days`` days of history before it (the building's schedule
with operator overrides, seed 0), CLUE fitted as configured, and on held-out days of that
history (each day predicted from the others) the flag ``σ > ε_z`` with one ε per zone, pooled
over zones, as a detector of ``|error| > e*``. Four filters side by side: the GP's σ or the σ
with the one-step error model (:mod:`agents.clue.error_model`), each translated by Eq. 11
("accuracy") or by "recall@accuracy" (:mod:`agents.clue.threshold`).

The defaults are the tuning histories (the weeks before April and October): the choice of the
error model's features and of the translation was made on them, never on the January and July
histories of the reported periods, which ``--periods jan jul`` prints for the record.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import pandas as pd
import torch

from agents.clue.agent import CLUEAgent, CLUEConfig, flag_samples, zone_epsilons
from envs import CITIES

FILTERS = (
    ("gp", "accuracy"),
    ("gp", "recall@accuracy"),
    ("gp+error", "accuracy"),
    ("gp+error", "recall@accuracy"),
)


def pooled_flag_quality(
    sigma: np.ndarray, abs_error: np.ndarray, epsilon: np.ndarray, e_star: float
) -> dict[str, float]:
    """Accuracy, precision, recall of ``σ_z > ε_z`` for ``|error| > e*`` over ``(5, n)``."""
    flagged = sigma > epsilon[:, None]
    large = abs_error > e_star
    tp = int((flagged & large).sum())
    return {
        "positives": int(large.sum()),
        "flagged": int(flagged.sum()),
        "accuracy": float((flagged == large).mean()),
        "precision": tp / flagged.sum() if flagged.any() else float("nan"),
        "recall": tp / large.sum() if large.any() else float("nan"),
    }


def flag_table(
    cities: list[str], periods: list[str], config: CLUEConfig, days: int
) -> pd.DataFrame:
    """One row per city, period and filter."""
    from agents.data import collect

    rows = []
    for city in cities:
        for period in periods:
            data = collect(city, days=days, before=period, seed=config.seed)
            agent = CLUEAgent.from_dataset(data, dataclasses.replace(config, days=days))
            for flag_sigma, rule in FILTERS:
                c = dataclasses.replace(config, flag_sigma=flag_sigma, translation=rule)
                errors, sigmas, _ = flag_samples(agent.gp, c)
                e, s = errors.numpy(), sigmas.numpy()
                eps = zone_epsilons(s, e, c)
                rows.append(
                    {"city": city, "history before": period, "σ": flag_sigma, "rule": rule}
                    | pooled_flag_quality(s, e, eps, c.e_star)
                )
    return pd.DataFrame(rows)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--cities", nargs="+", default=["Pittsburgh", "Tucson", "NewYork"], choices=list(CITIES)
    )
    parser.add_argument("--periods", nargs="+", default=["apr", "oct"])
    parser.add_argument("--days", type=int, default=7)
    parser.add_argument("--e-star", type=float, default=0.5)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    table = flag_table(args.cities, args.periods, CLUEConfig(e_star=args.e_star), args.days)
    print(f"e* = {args.e_star} °C, {args.days} days of history, held-out days, zones pooled")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))


if __name__ == "__main__":
    main()
