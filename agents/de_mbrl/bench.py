"""DE-MBRL's cost: ``python -m agents.de_mbrl.bench [--days 183] [--device cuda]``.

Prints, for Pittsburgh with ``--days`` of history before January: the collection time, the
ensemble's training time (``--epochs``, default the paper's 150, with a tqdm bar), its one-step
MAE over the first 7 days of January (default schedule with overrides, another seed), and the
decision time of the full planner (K = 1000, H = 20) over ``--decisions`` decisions.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np
import torch

from agents.data import collect
from agents.de_mbrl.agent import DEMBRLAgent, DEMBRLConfig
from agents.de_mbrl.data import collect_history
from agents.features import transitions
from envs import FiveZoneEnv

CITY = "Pittsburgh"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="DE-MBRL training and decision cost.")
    p.add_argument("--days", type=int, default=183, help="days of history (default 183)")
    p.add_argument("--epochs", type=int, default=DEMBRLConfig.epochs)
    p.add_argument("--decisions", type=int, default=10)
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument("--device", default="cpu")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    config = dataclasses.replace(
        DEMBRLConfig(), days=args.days, epochs=args.epochs, device=args.device
    )
    env = FiveZoneEnv(city=CITY, period="jan")
    t0 = time.perf_counter()
    data = collect_history(env, args.days, seed=config.seed, progress=True)
    t1 = time.perf_counter()
    agent = DEMBRLAgent.from_dataset(data, config, progress=True)
    t2 = time.perf_counter()
    print(
        f"{CITY}, {len(data)} steps ({args.days} days): collect {t1 - t0:.1f} s, train "
        f"{args.epochs} epochs {t2 - t1:.1f} s on {args.device}, {args.threads} thread(s)"
    )
    test = collect(CITY, days=7, before=(8, 1), seed=1000)
    x, y = transitions(
        test.observations, test.actions, test.next_zone_temperature, test.forecast_steps
    )
    mean, var = agent.model.predict_change(x)
    print(
        f"one-step MAE Jan 1-7: {float((mean.cpu().double() - y).abs().mean()):.3f} °C, "
        f"mean σ {float(var.sqrt().mean()):.3f} °C"
    )
    times, state = [], None
    for i, obs in enumerate(test.observations[: args.decisions]):
        start = time.perf_counter()
        _, state = agent.predict(obs, state, np.array([i == 0]))
        times.append(time.perf_counter() - start)
    print(
        f"decision (K={config.samples}, H={config.horizon}): median "
        f"{1e3 * statistics.median(times):.0f} ms over {len(times)}"
    )


if __name__ == "__main__":
    main()
