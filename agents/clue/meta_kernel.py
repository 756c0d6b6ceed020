"""Meta kernel learning (paper Algorithm 1, Eqs. 9–10): a kernel prior from reference buildings.

``python -m agents.clue.meta_kernel`` regenerates the shipped prior
(``agents/clue/priors/five_zone_meta.pt``; its metadata record the command, tasks and timing).

Tasks 𝒯ᵢ. A task is a (reference building, reference city, time window) dataset: a variant of
the five-zone building (:func:`envs.variants.building_variant`: envelope, mass, windows,
infiltration and solar gains scattered by up to ±25 %) in one of :data:`envs.REFERENCE_CITIES`
(never Pittsburgh, Tucson or New York, so no evaluated city's weather is seen), over a
``window_days`` window starting on a random day of the year, recorded with the building's
schedule and operator overrides (:func:`agents.data.collect`). One prior therefore serves the
three target cities.

Algorithm 1, as implemented (:func:`meta_learn`). Every outer iteration samples a batch of
tasks; for each task, an inner step ``θ'ᵢ = θ − α ∇L_𝒯ᵢ(θ)`` on one random subset of the task
(256 points in 4-hour blocks), then the outer loss ``Σᵢ L_𝒯ᵢ(θ'ᵢ)`` on another subset of the
same task and an Adam step of size β on θ. ``L`` is Eq. 9's held-out MSE. The gradient through
the inner step is first-order (``second_order=True`` differentiates through it; it costs about
3× and measured no better here). The paper's α = β = 1e-3 barely moves θ from its
initialisation in 800 iterations with Adam; we use α = 1e-2 (SGD inner step) and β = 1e-2
(Adam), 800 iterations, which converge (the outer loss flattens; history saved with the prior).

Standardisation: inputs and targets are standardised by the statistics of all meta-training
data, and those statistics ship with the prior, so the learned Θ keeps its meaning when applied
to a new building.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch.func import functional_call

from agents.clue.gp import KernelHyperparameters, holdout_blocks, minibatch
from agents.features import Standardizer, transitions

PRIOR_PATH = Path(__file__).parent / "priors" / "five_zone_meta.pt"
FORMAT = "clue-gym/kernel-prior/1"


@dataclass(frozen=True)
class MetaConfig:
    """Meta kernel learning settings."""

    cities: tuple[str, ...] = (
        "Chicago",
        "Aurora",
        "Golden",
        "Sterling",
        "PortAngeles",
        "Helsinki",
        "Stockholm",
        "Granada",
    )
    """Reference cities (must exclude the target cities)."""
    variants_per_city: int = 2
    """Reference buildings per city."""
    windows_per_variant: int = 2
    """Time windows per (building, city)."""
    window_days: int = 14
    """Days per task."""
    iterations: int = 800
    """Outer iterations."""
    tasks_per_iteration: int = 4
    """Tasks per outer batch."""
    inner_lr: float = 1e-2
    """α, SGD step of the inner update."""
    outer_lr: float = 1e-2
    """β, Adam step of the outer update."""
    batch_points: int = 256
    """Points per loss evaluation."""
    kernel: str = "full"
    """"full" or "ard"."""
    second_order: bool = False
    """Differentiate through the inner step."""
    seed: int = 0
    """Seeds tasks and optimisation."""


def make_tasks(
    config: MetaConfig, progress: bool = False
) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """The raw ``(x (5, n, 8), y (5, n))`` of every task."""
    from tqdm.auto import tqdm

    from agents.data import collect
    from envs import TARGET_CITIES, building_variant

    leaked = set(config.cities) & set(TARGET_CITIES)
    if leaked:
        raise ValueError(
            f"meta-training cities {sorted(leaked)} are evaluation cities; "
            "meta learning must not see the target city's weather"
        )
    rng = np.random.default_rng(config.seed)
    specs = [
        (c, v, w)
        for c in config.cities
        for v in range(config.variants_per_city)
        for w in range(config.windows_per_variant)
    ]
    tasks = []
    for i, (city, v, _) in enumerate(tqdm(specs, desc="reference tasks", disable=not progress)):
        building = building_variant(seed=1000 * config.seed + 97 * config.cities.index(city) + v)
        start = int(rng.integers(1, 366))
        data = collect(
            city,
            days=config.window_days,
            before=(start, 1),
            seed=config.seed + i,
            env_kwargs={"building": str(building)},
        )
        tasks.append(
            transitions(
                data.observations, data.actions, data.next_zone_temperature, data.forecast_steps
            )
        )
    return tasks


def meta_learn(
    tasks: list[tuple[torch.Tensor, torch.Tensor]], config: MetaConfig, progress: bool = False
) -> tuple[KernelHyperparameters, Standardizer, list[float]]:
    """Algorithm 1 over ``tasks``; returns (θ, the standardiser, outer-loss history)."""
    from tqdm.auto import tqdm

    standardizer = Standardizer.fit(
        torch.cat([x for x, _ in tasks], dim=1), torch.cat([y for _, y in tasks], dim=1)
    )
    data = [(standardizer.inputs(x), standardizer.targets(y)) for x, y in tasks]
    hyper = KernelHyperparameters(full=config.kernel == "full").double()
    names = [n for n, _ in hyper.named_parameters()]
    opt = torch.optim.Adam(hyper.parameters(), lr=config.outer_lr)
    gen = torch.Generator().manual_seed(config.seed)
    history = []

    def loss_at(params: dict[str, torch.Tensor], x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        xb, yb = minibatch(x, y, config.batch_points, gen)
        return functional_call(hyper, params, (xb, yb, holdout_blocks(xb.shape[1], gen), "mse"))

    for _ in tqdm(range(config.iterations), desc="meta kernel learning", disable=not progress):
        theta: dict[str, torch.Tensor] = dict(hyper.named_parameters())
        picks = torch.randperm(len(data), generator=gen)[: config.tasks_per_iteration]
        opt.zero_grad()
        total = 0.0
        for t in picks.tolist():
            x, y = data[t]
            inner = loss_at(theta, x, y)
            grads = torch.autograd.grad(
                inner, [theta[n] for n in names], create_graph=config.second_order
            )
            adapted = {
                n: theta[n] - config.inner_lr * (g if config.second_order else g.detach())
                for n, g in zip(names, grads, strict=True)
            }
            outer = loss_at(adapted, x, y)
            outer.backward()
            total += float(outer.detach())
        opt.step()
        history.append(total / len(picks))
    return hyper, standardizer, history


def save_prior(
    path: Path, hyper: KernelHyperparameters, standardizer: Standardizer, meta: dict
) -> None:
    """Write a prior: tensors plus a JSON metadata string (loads with ``weights_only``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(
        {
            "format": FORMAT,
            "full": hyper.full,
            "hyper": {k: v.detach() for k, v in hyper.state_dict().items()},
            "standardizer": standardizer.state_dict(),
            "meta": json.dumps(meta),
        },
        path,
    )


def load_prior(path: Path | None = None) -> tuple[KernelHyperparameters, Standardizer]:
    """The shipped prior (``path=None``) or one written by :func:`save_prior`."""
    p = PRIOR_PATH if path is None else Path(path)
    if not p.is_file():
        raise FileNotFoundError(
            f"no kernel prior at {p}; regenerate the shipped one with "
            "`python -m agents.clue.meta_kernel` or use prior='scratch'"
        )
    blob = torch.load(p, weights_only=True)
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ValueError(
            f"{p} is not a kernel prior (format {FORMAT!r}); write one with "
            "`python -m agents.clue.meta_kernel --out PATH`"
        )
    _warn_if_other_world(json.loads(blob.get("meta") or "{}"), p)
    hyper = KernelHyperparameters(full=bool(blob["full"])).double()
    hyper.load_state_dict(blob["hyper"])
    return hyper, Standardizer.from_state_dict(blob["standardizer"])


def prior_worlds(cities: tuple[str, ...]) -> dict[str, dict]:
    """``{city: world record}`` of the reference cities a prior is meta-learned in."""
    from envs.fingerprint import world_fingerprint

    return {city: world_fingerprint(city).to_dict() for city in cities}


def _warn_if_other_world(meta: dict, path: Path) -> None:
    """Warn if a prior was meta-learned in other worlds than its reference cities' today.

    A prior without ``worlds`` (the shipped one, learned on this world before it was
    fingerprinted) loads silently.
    """
    from envs.fingerprint import warn_if_other_world, world_fingerprint

    fix = "regenerate it with `python -m agents.clue.meta_kernel`"
    for city, recorded in (meta.get("worlds") or {}).items():
        try:
            current = world_fingerprint(city)
        except ValueError:
            continue  # a city this checkout does not ship
        if not warn_if_other_world(recorded, current, f"kernel prior {path} ({city})", fix):
            return


def prior_metadata(path: Path | None = None) -> dict:
    """The metadata recorded with a prior (command, config, timings, loss history)."""
    blob = torch.load(PRIOR_PATH if path is None else Path(path), weights_only=True)
    return json.loads(blob["meta"])


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="Meta kernel learning (CLUE Algorithm 1).")
    p.add_argument(
        "--out",
        type=Path,
        default=Path("results") / PRIOR_PATH.name,
        help="where to write the prior (default: results/, outside the package)",
    )
    p.add_argument(
        "--write",
        action="store_true",
        help=f"overwrite the shipped prior ({PRIOR_PATH.relative_to(PRIOR_PATH.parents[3])})",
    )
    p.add_argument("--iterations", type=int, default=MetaConfig.iterations)
    p.add_argument("--kernel", choices=("full", "ard"), default="full")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    args = p.parse_args(argv)
    if args.write:
        args.out = PRIOR_PATH
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        p.error(f"--out {args.out}: cannot make its folder ({error.strerror}); give another --out")
    torch.set_num_threads(args.threads)
    config = MetaConfig(iterations=args.iterations, kernel=args.kernel, seed=args.seed)
    t0 = time.perf_counter()
    tasks = make_tasks(config, progress=True)
    t1 = time.perf_counter()
    hyper, standardizer, history = meta_learn(tasks, config, progress=True)
    t2 = time.perf_counter()
    meta = {
        "command": "python -m agents.clue.meta_kernel " + " ".join(argv or []),
        "config": asdict(config),
        "tasks": len(tasks),
        "points_per_task": int(tasks[0][0].shape[1]),
        "data_seconds": round(t1 - t0, 1),
        "meta_learning_seconds": round(t2 - t1, 1),
        "torch_threads": args.threads,
        "outer_loss": [round(v, 5) for v in history],
        "worlds": prior_worlds(config.cities),
    }
    save_prior(args.out, hyper, standardizer, meta)
    shown = {k: v for k, v in meta.items() if k not in ("outer_loss", "worlds")}
    print(json.dumps(shown, indent=1))
    print(
        f"outer loss: first 20 mean {np.mean(history[:20]):.4f}, last 20 mean "
        f"{np.mean(history[-20:]):.4f}; wrote {args.out}"
    )


if __name__ == "__main__":
    main()
