"""Choosing the sensor check's knobs by measurement, off the reported months.

``python -m agents.sensor_tuning`` (``--config default`` for the paper-sized, online CLUE
agent, ``CLUEConfig()``; the default is the small agent of the tests) runs a CLUE agent with
both tests of the sensor check recording only (so the closed loop does not depend on the
knobs) in April and October of Pittsburgh, Tucson and New York — never January or July, the
months the paper suite reports — and records every zone's one-step residual ``reading −
predicted mean``, the predicted σ and the shadow residual ``reading − n_s-step open-loop
prediction`` (:mod:`agents.planning.sensor_check`):

* clean: ``--clean-days`` days from the 10th, no fault;
* stuck, drift (1 °C/h) and bias (+3 °C) (``--faults``): the same start, one run each with
  that fault on every zone, zone z starting at 06:00 + 3(z − 1) h (five times of day per
  run), so each city-month gives five detection delays of each kind.

Each run starts from a copy of the freshly fitted agent (an online agent would otherwise
learn the period from the run before). It then replays both CUSUMs of
:class:`agents.planning.sensor_check.SensorCheck` offline over a grid of (r, k, h) for the
one-step test and (r_s, k_s, h_s) for the shadow test, a zone distrusted when either alarms,
and prints, per row, the false-distrust rate of the clean runs (share of zone-steps
distrusted) and, per fault, how many of the 30 faults were detected within ``--window``
steps of their start, the median and largest delay in steps and ``miss°C``, the largest gap
between reading and truth a missed fault reached in the window. Offline replay is exact for
the delays (until its first alarm a zone's decisions do not depend on the check, and an
online agent holds each transition back for the window before learning it) and, for the clean
runs, approximates the closed loop after a false alarm; the chosen row is therefore run again
closed-loop on the clean periods and its measured rate printed. ``--save`` writes the
recorded runs, ``--load`` replays another grid over them without the closed loop.

The chosen row: the fewest undetected faults among rows with a false-distrust rate ≤
``--max-false`` (default 1 %), then the smallest sum of the median stuck and drift delays.
"""

from __future__ import annotations

import argparse
import copy
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.data import collect
from agents.planning.sensor_check import DEFAULT_SHADOW_STEPS, SensorCheck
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
GRID_RS = (0.5, 1.0)
GRID_KS = (1.0, 1.5)
GRID_HS = (5.0, 10.0)


@dataclass
class Run:
    """One episode's one-step residuals and σ, shadow residuals, |reading − true| ``(n, 5)``
    °C and distrust ``(n, 5)``."""

    error: np.ndarray
    sigma: np.ndarray
    shadow: np.ndarray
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
    shadow = np.full((steps, N_ZONES), np.nan)
    distrusted = np.zeros((steps, N_ZONES), bool)
    pred = psig = np.full(N_ZONES, np.nan)
    for t in range(steps):
        temps = layout.get(obs, "zone_temperature").astype(np.float64)
        error[t], sigma[t] = temps - pred, psig
        true = layout.get(info.get("true_observation", obs), "zone_temperature")
        gap[t] = np.abs(temps - true)
        action, state = agent.predict(obs, state, np.array([t == 0]))
        shadow[t] = agent.shadow_error
        record = agent.last_decision
        assert record is not None
        distrusted[t] = record["distrusted"]
        pred, psig = record["predicted_temperature"], record["predicted_sigma"]
        obs, _, _, _, info = env.step(action)
    return Run(error, sigma, shadow, gap, distrusted)


@dataclass(frozen=True)
class Knobs:
    """One grid point: the one-step test's r, k, h and the shadow test's r_s, k_s, h_s."""

    r: float
    k: float
    h: float
    rs: float
    ks: float
    hs: float

    def standardised(self, run: Run) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 5)`` the one-step and the shadow residuals of ``run`` in units of scale."""
        return (
            run.error / np.sqrt(run.sigma**2 + self.r**2),
            run.shadow / self.rs,
        )


def replay(run: Run, knobs: Knobs) -> np.ndarray:
    """``(n, 5)`` the zones the two checks distrust over ``run`` (either test)."""
    one, shadow = SensorCheck(k=knobs.k, h=knobs.h), SensorCheck(k=knobs.ks, h=knobs.hs)
    u, v = knobs.standardised(run)
    zero, unit = np.zeros(N_ZONES), np.ones(N_ZONES)
    out = np.zeros(run.error.shape, bool)
    for t in range(len(u)):
        out[t] = one.update(u[t], zero, zero, unit) | shadow.update(v[t], zero, zero, unit)
    return out


def delays(run: Run, knobs: Knobs, window: int) -> tuple[np.ndarray, np.ndarray]:
    """``(5,)`` steps from each zone's fault start to the first alarm of either test (-1:
    none in window), and ``(5,)`` the largest |reading − true| °C before it (over the window
    if none)."""
    starts = fault_starts()
    out, gap = np.full(N_ZONES, -1), np.zeros(N_ZONES)
    u, v = knobs.standardised(run)
    for z, s in enumerate(starts):
        w = slice(s, s + window + 1)
        a = SensorCheck.first_alarm(u[w, z, None], knobs.k, knobs.h)[0]
        b = SensorCheck.first_alarm(v[w, z, None], knobs.ks, knobs.hs)[0]
        out[z] = min((d for d in (a, b) if d >= 0), default=-1)
        gap[z] = run.gap[w, z][: out[z] if out[z] >= 0 else None].max(initial=0.0)
    return out, gap


def record(
    config: CLUEConfig, clean_days: int, window: int, kinds: Sequence[str]
) -> tuple[dict[str, list[Run]], list[tuple[str, CLUEAgent, FiveZoneEnv]]]:
    """Run every city-month clean and with each fault kind (checks recording only); each run
    starts from a copy of the freshly fitted agent, so no run learns from another."""
    steps_faulted = int(fault_starts()[-1]) + window + 1
    clean_steps = clean_days * 24 * STEPS_PER_HOUR
    runs: dict[str, list[Run]] = {"clean": [], **{k: [] for k in kinds}}
    agents: list[tuple[str, CLUEAgent, FiveZoneEnv]] = []
    t0 = time.perf_counter()
    for city, (month, date) in itertools.product(TARGET_CITIES, MONTHS.items()):
        env = FiveZoneEnv(city, period=(date, max(clean_days, 2)))
        data = collect(city, days=config.days, before=(date, 2), seed=config.seed)
        agent = CLUEAgent.from_dataset(data, config)
        agent.sensor_check = SensorCheck(h=math.inf)  # record only: the loop ignores them
        agent.shadow_check = SensorCheck(h=math.inf)
        runs["clean"].append(episode(env, copy.deepcopy(agent), clean_steps))
        for kind in kinds:
            faults = [
                SensorFault(kind, z + 1, start=int(s), magnitude=FAULTS[kind])
                for z, s in enumerate(fault_starts())
            ]
            runs[kind].append(
                episode(SensorFaults(env, faults), copy.deepcopy(agent), steps_faulted)
            )
        agents.append((f"{city} {month}", agent, env))
        print(f"{city} {month}: recorded ({time.perf_counter() - t0:.0f} s)", flush=True)
    return runs, agents


def save_runs(path: str, runs: dict[str, list[Run]]) -> None:
    """Write the recorded runs (``.npz``) so the grid can be replayed without the loop."""
    arrays = {
        f"{kind}/{i}/{field}": getattr(run, field)
        for kind, rs in runs.items()
        for i, run in enumerate(rs)
        for field in ("error", "sigma", "shadow", "gap", "distrusted")
    }
    np.savez_compressed(path, **arrays)


def load_runs(path: str) -> dict[str, list[Run]]:
    """Read runs written by :func:`save_runs`."""
    blob = np.load(path)
    runs: dict[str, dict[int, dict[str, np.ndarray]]] = {}
    for key in blob.files:
        kind, i, field = key.split("/")
        runs.setdefault(kind, {}).setdefault(int(i), {})[field] = blob[key]
    return {kind: [Run(**rs[i]) for i in sorted(rs)] for kind, rs in runs.items()}


def main(argv: Sequence[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", choices=("small", "default"), default="small")
    parser.add_argument("--clean-days", type=int, default=2)
    parser.add_argument("--window", type=int, default=16, help="steps to detect within")
    parser.add_argument("--faults", nargs="+", choices=tuple(FAULTS), default=tuple(FAULTS))
    parser.add_argument("--r", type=float, nargs="+", default=GRID_R, help="r grid, °C")
    parser.add_argument("--k", type=float, nargs="+", default=GRID_K, help="k grid")
    parser.add_argument("--h", type=float, nargs="+", default=GRID_H, help="h grid")
    parser.add_argument("--rs", type=float, nargs="+", default=GRID_RS, help="r_s grid, °C")
    parser.add_argument("--ks", type=float, nargs="+", default=GRID_KS, help="k_s grid")
    parser.add_argument("--hs", type=float, nargs="+", default=GRID_HS, help="h_s grid")
    parser.add_argument(
        "--max-false", type=float, default=0.01, help="the false-distrust bound of the choice"
    )
    parser.add_argument("--save", help="write the recorded runs here (.npz)")
    parser.add_argument(
        "--load", help="replay runs written by --save instead of recording (no closed loop)"
    )
    args = parser.parse_args(argv)
    config = SMALL if args.config == "small" else CLUEConfig()
    t0 = time.perf_counter()
    agents: list[tuple[str, CLUEAgent, FiveZoneEnv]] = []
    if args.load:
        runs = load_runs(args.load)
    else:
        runs, agents = record(config, args.clean_days, args.window, args.faults)
        if args.save:
            save_runs(args.save, runs)
    kinds = [k for k in runs if k != "clean"]
    clean = runs["clean"]
    rms = np.sqrt(np.nanmean(np.concatenate([r.error for r in clean]) ** 2, axis=0))
    shadow_rms = np.sqrt(np.nanmean(np.concatenate([r.shadow for r in clean]) ** 2, axis=0))
    print(f"\nclean one-step residual RMS per zone (°C): {np.round(rms, 3).tolist()}")
    print(
        f"clean {DEFAULT_SHADOW_STEPS}-step shadow residual RMS per zone (°C): "
        f"{np.round(shadow_rms, 3).tolist()}"
    )
    print(f"\ndetected within {args.window} steps of the start")
    print(f"{'':42} |" + "".join(f" {k:<18} |" for k in kinds))
    print(
        f"{'r':>4} {'k':>4} {'h':>4} {'rs':>4} {'ks':>4} {'hs':>4} {'false%':>6} |"
        + " det  med max  miss |" * len(kinds)
    )
    rows = []
    grid = itertools.product(args.r, args.k, args.h, args.rs, args.ks, args.hs)
    for knobs in (Knobs(*point) for point in grid):
        false = float(np.mean(np.concatenate([replay(run, knobs) for run in clean])))
        cells, missed, medians = [], 0, {}
        for kind in kinds:
            found = [delays(run, knobs, args.window) for run in runs[kind]]
            d = np.concatenate([f[0] for f in found])
            gap = np.concatenate([f[1] for f in found])[d < 0]
            hit = d[d >= 0]
            missed += int(np.sum(d < 0))
            medians[kind] = float(np.median(hit)) if len(hit) else math.inf
            cells.append(
                f"{len(hit):>2}/{len(d):<2} {medians[kind]:>3.0f} "
                f"{(hit.max() if len(hit) else -1):>3} {gap.max(initial=0.0):>5.2f}"
            )
        rows.append((knobs, false, missed, sum(medians.get(k, 0.0) for k in ("stuck", "drift"))))
        k = knobs
        print(
            f"{k.r:>4} {k.k:>4} {k.h:>4} {k.rs:>4} {k.ks:>4} {k.hs:>4} {100 * false:>6.2f} | "
            + " | ".join(cells)
            + " |"
        )
    ok = [row for row in rows if row[1] <= args.max_false] or rows
    best, false, missed, _ = min(ok, key=lambda row: (row[2], row[3]))
    print(f"\nchosen: {best} (offline false-distrust {100 * false:.2f} %)")
    result: dict[str, object] = {"knobs": best, "false_offline": false}
    if agents:
        closed = []
        for _, agent, env in agents:
            fresh = copy.deepcopy(agent)
            fresh.sensor_check = SensorCheck(k=best.k, h=best.h)
            fresh.residual_scale = np.full(N_ZONES, best.r)
            fresh.shadow_check = SensorCheck(k=best.ks, h=best.hs)
            fresh.shadow_scale = np.full(N_ZONES, best.rs)
            closed.append(episode(env, fresh, args.clean_days * 24 * STEPS_PER_HOUR).distrusted)
        rate = float(np.mean(np.concatenate(closed)))
        print(
            f"closed loop, clean runs ({len(closed)} x {len(closed[0])} steps x {N_ZONES} "
            f"zones): false-distrust {100 * rate:.2f} % of zone-steps"
        )
        result["false_closed_loop"] = rate
    print(f"({time.perf_counter() - t0:.0f} s)")
    return result


if __name__ == "__main__":
    main()
