"""Choosing the sensor check's r, k and h by measurement, off the reported months.

``python -m agents.sensor_tuning`` (``--config default`` for the paper-sized CLUE agent; the
default is the small agent of the tests) runs a CLUE agent with the sensor check switched off
(so the closed loop does not depend on the knobs) in April and October of Pittsburgh, Tucson
and New York — never January or July, the months the paper suite reports — and records every
zone's one-step residual ``reading − predicted mean`` and the predicted σ:

* clean: ``--clean-days`` days from the 10th, no fault;
* stuck, drift (1 °C/h) and bias (+3 °C): the same start, one run each with that fault on
  every zone, zone z starting at 06:00 + 3(z − 1) h (five times of day per run), so each
  city-month gives five detection delays of each kind.

It then replays the CUSUM of :class:`agents.planning.sensor_check.SensorCheck` offline over a
grid of (r, k, h) and prints, per row, the false-distrust rate of the clean runs (share of
zone-steps distrusted) and, per fault, how many of the 30 faults were detected within
``--window`` steps of their start and the median and largest delay in steps. Offline replay
is exact for the delays (until its first alarm a zone's decisions do not depend on the
check) and, for the clean runs, approximates the closed loop after a false alarm; the chosen
row is therefore run again closed-loop on the clean periods and its measured rate printed.

The chosen row: the fewest undetected faults among rows with a false-distrust rate ≤ 1 %,
then the smallest sum of the median stuck and drift delays.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.data import collect
from agents.planning.sensor_check import SensorCheck
from envs import N_ZONES, TARGET_CITIES, FiveZoneEnv, SensorFault, SensorFaults
from envs.rules import STEPS_PER_HOUR

#: The tuning months: never January or July (the reported months).
MONTHS = {"apr": "04-10", "oct": "10-10"}
SMALL = CLUEConfig(days=2, finetune_iterations=5, samples=32, horizon=4, inducing=16)
FAULTS = {"stuck": 0.0, "drift": 1.0, "bias": 3.0}
#: zone z's fault starts at 06:00 + 3 (z − 1) hours of the run's first day
FIRST_START = 6 * STEPS_PER_HOUR
STAGGER = 3 * STEPS_PER_HOUR
GRID_R = (0.25, 0.4, 0.6)
GRID_K = (0.5, 1.0, 1.5)
GRID_H = (5.0, 10.0, 20.0)


@dataclass
class Run:
    """One episode's residuals, σ, |reading − true| ``(n, 5)`` °C and distrust ``(n, 5)``."""

    error: np.ndarray
    sigma: np.ndarray
    gap: np.ndarray
    distrusted: np.ndarray


def fault_starts() -> np.ndarray:
    """``(5,)`` the step each zone's fault starts at."""
    return FIRST_START + STAGGER * np.arange(N_ZONES)


def episode(env: FiveZoneEnv | SensorFaults, agent: CLUEAgent, steps: int) -> Run:
    """Run ``agent`` for ``steps`` steps and record its residuals, σ and distrust."""
    layout = agent.layout
    obs, info = env.reset(seed=0)
    state = None
    gap = np.zeros((steps, N_ZONES))
    error, sigma = np.full((steps, N_ZONES), np.nan), np.full((steps, N_ZONES), np.nan)
    distrusted = np.zeros((steps, N_ZONES), bool)
    pred = psig = np.full(N_ZONES, np.nan)
    for t in range(steps):
        temps = layout.get(obs, "zone_temperature").astype(np.float64)
        error[t], sigma[t] = temps - pred, psig
        true = layout.get(info.get("true_observation", obs), "zone_temperature")
        gap[t] = np.abs(temps - true)
        action, state = agent.predict(obs, state, np.array([t == 0]))
        record = agent.last_decision
        assert record is not None
        distrusted[t] = record["distrusted"]
        pred, psig = record["predicted_temperature"], record["predicted_sigma"]
        obs, _, _, _, info = env.step(action)
    return Run(error, sigma, gap, distrusted)


def replay(run: Run, r: float, check: SensorCheck) -> np.ndarray:
    """``(n, 5)`` the zones ``check`` distrusts over ``run`` with residual scale ``r``."""
    check.reset()
    out = np.zeros(run.error.shape, bool)
    for t in range(len(run.error)):
        out[t] = check.update(run.error[t], np.zeros(N_ZONES), run.sigma[t], np.full(N_ZONES, r))
    return out


def delays(run: Run, r: float, k: float, h: float, window: int) -> tuple[np.ndarray, np.ndarray]:
    """``(5,)`` steps from each zone's fault start to its first alarm (-1: none in window),
    and ``(5,)`` the largest |reading − true| °C before it (over the window if none)."""
    starts = fault_starts()
    out, gap = np.full(N_ZONES, -1), np.zeros(N_ZONES)
    for z, s in enumerate(starts):
        w = slice(s, s + window + 1)
        u = run.error[w, z] / np.sqrt(run.sigma[w, z] ** 2 + r**2)
        out[z] = SensorCheck.first_alarm(u[:, None], k, h)[0]
        gap[z] = run.gap[w, z][: out[z] if out[z] >= 0 else None].max(initial=0.0)
    return out, gap


def main(argv: Sequence[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", choices=("small", "default"), default="small")
    parser.add_argument("--clean-days", type=int, default=2)
    parser.add_argument("--window", type=int, default=48, help="steps to detect within")
    parser.add_argument("--r", type=float, nargs="+", default=GRID_R, help="r grid, °C")
    parser.add_argument("--k", type=float, nargs="+", default=GRID_K, help="k grid")
    parser.add_argument("--h", type=float, nargs="+", default=GRID_H, help="h grid")
    args = parser.parse_args(argv)
    config = SMALL if args.config == "small" else CLUEConfig()
    steps_faulted = int(fault_starts()[-1]) + args.window + 1
    clean_steps = args.clean_days * 24 * STEPS_PER_HOUR
    runs: dict[str, list[Run]] = {"clean": [], **{k: [] for k in FAULTS}}
    agents: list[tuple[str, CLUEAgent, FiveZoneEnv]] = []
    t0 = time.perf_counter()
    for city, (month, date) in itertools.product(TARGET_CITIES, MONTHS.items()):
        env = FiveZoneEnv(city, period=(date, max(args.clean_days, 2)))
        data = collect(city, days=config.days, before=(date, 2), seed=config.seed)
        agent = CLUEAgent.from_dataset(data, config)
        agent.sensor_check = SensorCheck(h=math.inf)  # record only: the loop ignores it
        runs["clean"].append(episode(env, agent, clean_steps))
        for kind, magnitude in FAULTS.items():
            faults = [
                SensorFault(kind, z + 1, start=int(s), magnitude=magnitude)
                for z, s in enumerate(fault_starts())
            ]
            runs[kind].append(episode(SensorFaults(env, faults), agent, steps_faulted))
        agents.append((f"{city} {month}", agent, env))
        print(f"{city} {month}: recorded ({time.perf_counter() - t0:.0f} s)", flush=True)
    clean = runs["clean"]
    rms = np.sqrt(np.nanmean(np.concatenate([r.error for r in clean]) ** 2, axis=0))
    print(f"\nclean one-step residual RMS per zone (°C): {np.round(rms, 3).tolist()}")
    print(f"\n{'':21} |" + "".join(f" {k:<18} |" for k in FAULTS))
    print(f"{'r':>4} {'k':>4} {'h':>4} {'false%':>6} |" + " det  med max  miss |" * len(FAULTS))
    rows = []
    for r, k, h in itertools.product(args.r, args.k, args.h):
        check = SensorCheck(k=k, h=h)
        false = float(np.mean(np.concatenate([replay(run, r, check) for run in clean])))
        cells, missed, medians = [], 0, {}
        for kind in FAULTS:
            found = [delays(run, r, k, h, args.window) for run in runs[kind]]
            d = np.concatenate([f[0] for f in found])
            gap = np.concatenate([f[1] for f in found])[d < 0]
            hit = d[d >= 0]
            missed += int(np.sum(d < 0))
            medians[kind] = float(np.median(hit)) if len(hit) else math.inf
            cells.append(
                f"{len(hit):>2}/{len(d):<2} {medians[kind]:>3.0f} "
                f"{(hit.max() if len(hit) else -1):>3} {gap.max(initial=0.0):>5.2f}"
            )
        rows.append((r, k, h, false, missed, medians["stuck"] + medians["drift"]))
        print(f"{r:>4} {k:>4} {h:>4} {100 * false:>6.2f} | " + " | ".join(cells) + " |")
    ok = [row for row in rows if row[3] <= 0.01] or rows
    r, k, h, false, missed, _ = min(ok, key=lambda row: (row[4], row[5]))
    print(f"\nchosen: r={r} k={k} h={h} (offline false-distrust {100 * false:.2f} %)")
    closed = []
    for _, agent, env in agents:
        agent.sensor_check = SensorCheck(k=k, h=h)
        agent.residual_scale = np.full(N_ZONES, r)
        closed.append(episode(env, agent, clean_steps).distrusted)
    rate = float(np.mean(np.concatenate(closed)))
    print(
        f"closed loop, clean runs ({len(closed)} x {clean_steps} steps x {N_ZONES} zones): "
        f"false-distrust {100 * rate:.2f} % of zone-steps\n({time.perf_counter() - t0:.0f} s)"
    )
    return {"r": r, "k": k, "h": h, "false_offline": false, "false_closed_loop": rate}


if __name__ == "__main__":
    main()
