"""The ``clue-gym`` command line: envs, agents, evaluate, baselines, train, leaderboard, report.

Each subcommand is one :class:`Command` in a table (:func:`register_command`), and its options
are generated from frozen config dataclasses: one ``--flag`` per field, the help text taken from
the docstring under the field (or ``field(metadata={"help": ...})``). Later subcommands
(``train``, ``leaderboard``, ``report``) plug in the same way.
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clue_gym.config_args import add_dataclass_arguments, dataclass_from_args, parse_options
from clue_gym.metrics import DEFAULT_TOLERANCE_K, check_tolerance, column_legend

# The harness (matplotlib, the agents) and the commands' option sources (torch's training config,
# the leaderboard) are imported inside the commands that need them, and ``main`` builds only the
# chosen command's options: ``clue-gym --help`` and usage errors start without them.

__all__ = ["Command", "EvaluateArgs", "BaselinesArgs", "TrainArgs", "main", "register_command"]

PROG = "clue-gym"


class UsageError(Exception):
    """A mistake in the command line; printed as ``clue-gym <cmd>: error: ...``, exit code 2."""


@dataclass(frozen=True)
class Command:
    """One subcommand.

    Attributes:
        name: the subcommand word.
        help: one line for ``clue-gym --help``.
        description: the subcommand's own ``--help`` text.
        add_arguments: adds the subcommand's options to its parser.
        run: executes it from the parsed namespace and returns the exit code.
    """

    name: str
    help: str
    description: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


_COMMANDS: dict[str, Command] = {}


def register_command(command: Command) -> Command:
    """Add a subcommand to ``clue-gym`` (names are unique)."""
    if command.name in _COMMANDS:
        raise ValueError(f"subcommand {command.name!r} is already registered")
    _COMMANDS[command.name] = command
    return command


@dataclass(frozen=True)
class EvaluateArgs:
    """Options of ``clue-gym evaluate``."""

    agent: str = "default-schedule"
    """Registered agent name (`clue-gym agents` lists them)."""
    env: str = "CLUE-5Zone-Pittsburgh-v0"
    """Env id (`clue-gym envs` lists them)."""
    period: str = "jan"
    """Simulated period: a month (jan .. dec), year, or MM-DD:DAYS (01-09:1 is one day)."""
    seed: int = 0
    """Seed of the first episode (episode k uses seed + k)."""
    episodes: int = 1
    """Number of episodes."""
    tolerance: float = DEFAULT_TOLERANCE_K
    """Comfort tolerance, K: a zone-step is a violation when more than this outside the band."""
    baseline: bool = True
    """Also run the building's default schedule for the *_vs_default comparison."""
    out: str = "results"
    """Folder for the log CSV, summary JSON and one-day PNG (made if missing)."""
    plot_day: str | None = None
    """Day of the PNG as YYYY-MM-DD (default: the first weekday with occupancy)."""
    progress: bool | None = None
    """Show a progress bar (default: only when stderr is a terminal)."""

    def __post_init__(self) -> None:
        _check_run_args(self.tolerance, self.episodes)


@dataclass(frozen=True)
class BaselinesArgs:
    """Options of ``clue-gym baselines``."""

    period: str = "jan"
    """Simulated period: a month (jan .. dec), year, or MM-DD:DAYS (01-09:1 is one day)."""
    seed: int = 0
    """Seed of every run."""
    tolerance: float = DEFAULT_TOLERANCE_K
    """Comfort tolerance, K: a zone-step is a violation when more than this outside the band."""
    out: str = "results/baselines"
    """Folder for the per-run files and summary.csv (made if missing)."""
    progress: bool | None = None
    """Show a progress bar (default: only when stderr is a terminal)."""

    def __post_init__(self) -> None:
        _check_run_args(self.tolerance, 1)


def _env_options(ns: argparse.Namespace) -> Any:
    """The env options of the command line (a bad one is a usage error)."""
    from clue_gym.harness import EnvOptions

    try:
        return dataclass_from_args(EnvOptions, ns)
    except ValueError as error:
        raise UsageError(str(error)) from None


def _check_run_args(tolerance: float, episodes: int) -> None:
    """The run options checked before any work (a usage error names the fix)."""
    try:
        check_tolerance(tolerance)
    except ValueError as error:
        raise UsageError(f"--{error}") from None
    if episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {episodes}")


@dataclass(frozen=True)
class TrainArgs:
    """Options of ``clue-gym train`` besides the training config (``agents.model_free``)."""

    out: str = "models"
    """Folder for the run folder {env}__{algo}__{seed}/ (agent.zip, best_agent.zip,
    learning_curve.csv/png, train.json); made if missing."""


BASELINE_AGENTS = ("default-schedule", "sinergym-rbc")

# Columns of the printed summary table: (summary key, header, format).
TABLE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("city", "city", "{}"),
    ("agent", "agent", "{}"),
    ("energy_kwh", "energy kWh", "{:.1f}"),
    ("energy_kwh_per_m2", "kWh/m²", "{:.2f}"),
    ("violation_rate_occupied", "viol. occ. %", "{:.1%}"),
    ("discomfort_occupied_kh", "tdis occ. K·h", "{:.1f}"),
    ("discomfort_kh", "tdis all K·h", "{:.1f}"),
    ("cumulative_reward", "reward", "{:.1f}"),
    ("energy_ratio_vs_default", "energy/default", "{:.3f}"),
    ("decision_ms_median", "decide ms", "{:.3f}"),
)


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """Fixed-width text table of result summaries (``EvalResult.summary()`` mappings)."""
    cells = [[header for _, header, _ in TABLE_COLUMNS]]
    for row in rows:
        cells.append([_cell(row.get(key), fmt) for key, _, fmt in TABLE_COLUMNS])
    widths = [max(len(r[i]) for r in cells) for i in range(len(TABLE_COLUMNS))]
    lines = [
        "  ".join(
            c.rjust(w) if i > 1 else c.ljust(w)
            for i, (c, w) in enumerate(zip(r, widths, strict=True))
        )
        for r in cells
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    legend = column_legend([(key, header) for key, header, _ in TABLE_COLUMNS])
    return "\n".join([*lines, "", *textwrap.wrap(legend, 100, subsequent_indent="  ")])


def _cell(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and value != value):
        return "-"
    return fmt.format(value)


# --------------------------------------------------------------------------- envs / agents


def _add_nothing(parser: argparse.ArgumentParser) -> None:
    del parser


def _run_envs(args: argparse.Namespace) -> int:
    from clue_gym.registration import CITY_OF_ID, ENV_IDS

    width = max(len(i) for i in ENV_IDS)
    print(f"{'id'.ljust(width)}  city")
    for env_id in ENV_IDS:
        engine = "  (EnergyPlus itself; the energyplus extra)" if "EnergyPlus" in env_id else ""
        print(f"{env_id.ljust(width)}  {CITY_OF_ID[env_id]}{engine}")
    print(
        "\nperiods (--period): a month (jan .. dec; jan is 2,976 steps), year, or MM-DD:DAYS"
        " (01-09:1 is one day from January 9); steps are 15 minutes"
    )
    return 0


def _run_agents(args: argparse.Namespace) -> int:
    import dataclasses

    from clue_gym.agents_registry import agent_names, agent_spec
    from clue_gym.config_args import field_docs

    for name in agent_names():
        spec = agent_spec(name)
        print(f"{name}\n    {spec.description}")
        cls = spec.resolve_config_cls()
        docs = field_docs(cls)
        fixed = getattr(cls, "FIXED", ())
        for f in dataclasses.fields(cls):
            if f.name not in fixed:  # what defines the agent is not an option of it
                print(f"    -O {f.name}=...  {docs.get(f.name, '')} (default: {f.default!r})")
    print("\nuse: clue-gym evaluate --agent NAME [-O KEY=VALUE ...]")
    return 0


# --------------------------------------------------------------------------- evaluate


def _add_evaluate(parser: argparse.ArgumentParser) -> None:
    from clue_gym.harness import EnvOptions

    add_dataclass_arguments(parser, EvaluateArgs)
    parser.add_argument(
        "-O",
        "--agent-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="Set a field of the agent's config (repeatable; `clue-gym agents` "
        "lists each agent's options).",
    )
    group = parser.add_argument_group("env options", "passed to gymnasium.make")
    add_dataclass_arguments(group, EnvOptions)


def _run_evaluate(ns: argparse.Namespace) -> int:
    from clue_gym.agents_registry import UnknownAgentError, agent_spec
    from clue_gym.harness import SetupError, evaluate, parse_period
    from clue_gym.registration import ENV_IDS

    args = dataclass_from_args(EvaluateArgs, ns)
    env_options = _env_options(ns)
    try:
        spec = agent_spec(args.agent)
        if args.env not in ENV_IDS:
            raise UsageError(
                f"unknown env {args.env!r}; valid envs: {', '.join(ENV_IDS)} "
                f"(`clue-gym envs` lists them)"
            )
        period = parse_period(args.period)
        # the agent's own config dataclass, known only at run time (evaluate takes Any)
        config: Any = parse_options(spec.resolve_config_cls(), ns.agent_option)
        _check_plot_day(args.plot_day, args.env, period)
    except (UnknownAgentError, ValueError) as error:
        raise UsageError(str(error)) from None
    _check_out(Path(args.out))
    try:
        result = evaluate(
            args.agent,
            args.env,
            period=period,
            seed=args.seed,
            episodes=args.episodes,
            env_options=env_options,
            agent_config=config,
            tolerance=args.tolerance,
            baseline=args.baseline,
            progress=args.progress,
        )
    except SetupError as error:  # a bad model file, option or device: before any episode
        raise UsageError(str(error)) from None
    files = _save(result, Path(args.out), args.plot_day)
    print(format_table([result.summary()]))
    print()
    print(result.to_frame().T.to_string(header=False, float_format=lambda v: f"{v:.4g}"))
    print("\nwrote " + ", ".join(str(p) for p in files.values()))
    return 0


def _check_plot_day(day: str | None, env_id: str, period: Any) -> None:
    """A ``--plot-day`` that is a date inside the period (any year: the TMY year's calendar
    day is plotted), checked before the episode runs."""
    if day is None:
        return
    import datetime

    from envs import parse_period as env_period
    from envs.rules import STEPS_PER_DAY

    try:
        when = datetime.date.fromisoformat(day)
    except ValueError:
        raise ValueError(f"--plot-day takes a date as YYYY-MM-DD, got {day!r}") from None
    start, steps, _ = env_period(period)
    year = datetime.date(2001, 1, 1)  # a 365-day year, as the TMY year is
    first = year + datetime.timedelta(days=int(start) // STEPS_PER_DAY)
    last = first + datetime.timedelta(days=max(int(steps) // STEPS_PER_DAY, 1) - 1)
    inside = (when.month, when.day) != (2, 29) and first <= when.replace(year=2001) <= last
    if not inside:
        raise ValueError(
            f"--plot-day {day} is not a day of the period; pick one from "
            f"{first:%m-%d} to {last:%m-%d} (any year)"
        )


def _check_out(out: Path) -> None:
    """``--out`` made (with its parents) and writable before any work."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".clue-gym-write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise UsageError(
            f"--out {out} is not a writable folder ({error.strerror}); give another --out"
        ) from None


def _save(result: Any, out: Path, day: str | None) -> dict[str, Path]:
    if day is not None:  # the calendar day in the log's own year
        import datetime

        year = int(result.log["timestamp"].iloc[0].year)
        day = datetime.date.fromisoformat(day).replace(year=year).isoformat()
    files = result.save(out, plot=False)
    png = out / f"{result.run_name}.png"
    result.plot(png, day=day)
    files["png"] = png
    return files


# --------------------------------------------------------------------------- baselines


def _add_baselines(parser: argparse.ArgumentParser) -> None:
    add_dataclass_arguments(parser, BaselinesArgs)


def _run_baselines(ns: argparse.Namespace) -> int:
    import pandas as pd

    from clue_gym.harness import evaluate, parse_period
    from clue_gym.registration import RC_ENV_IDS

    args = dataclass_from_args(BaselinesArgs, ns)
    try:
        period = parse_period(args.period)
    except ValueError as error:
        raise UsageError(str(error)) from None
    out = Path(args.out)
    rows = []
    for env_id in RC_ENV_IDS:  # the benchmark's world (EnergyPlus's: the sim2real suite)
        default = None
        for name in BASELINE_AGENTS:  # default-schedule first: the others reuse it as baseline
            result = evaluate(
                name,
                env_id,
                period=period,
                seed=args.seed,
                tolerance=args.tolerance,
                baseline=default is None,
                progress=args.progress,
            )
            default = default or result
            result = result if result.comparison else result.with_baseline(default.metrics)
            result.save(out)
            rows.append(result.summary())
    print(f"rule-based controllers, period {rows[0]['period']}, seed {args.seed}")
    print(format_table(rows))
    summary = out / "summary.csv"
    pd.DataFrame(rows).to_csv(summary, index=False)
    print(f"\nwrote {summary} and one CSV/JSON/PNG per run in {out}/")
    return 0


# --------------------------------------------------------------------------- train


def _add_train(parser: argparse.ArgumentParser) -> None:
    from agents.model_free.train import TrainConfig
    from clue_gym.harness import EnvOptions

    add_dataclass_arguments(parser, TrainConfig)
    add_dataclass_arguments(parser, TrainArgs)
    group = parser.add_argument_group("env options", "passed to gymnasium.make")
    add_dataclass_arguments(group, EnvOptions)


def _run_train(ns: argparse.Namespace) -> int:
    from agents.model_free.hyperparams import HyperparamsError
    from agents.model_free.train import TrainConfig, start_days, train
    from clue_gym.registration import ENV_IDS

    try:
        config = dataclass_from_args(TrainConfig, ns)
        if config.env not in ENV_IDS:
            raise ValueError(
                f"unknown env {config.env!r}; valid envs: {', '.join(ENV_IDS)} "
                f"(`clue-gym envs` lists them)"
            )
        start_days(config.train_period, config.eval_period, config.episode_days)
    except ValueError as error:
        raise UsageError(str(error)) from None
    args = dataclass_from_args(TrainArgs, ns)
    env_options = _env_options(ns)
    if env_options.faults is not None:
        raise UsageError("--faults applies to evaluate (a fault scenario to test an agent in)")
    try:
        result = train(config, env_options.to_kwargs())
    except HyperparamsError as error:
        raise UsageError(str(error)) from None
    files = result.save(Path(args.out))
    print(
        f"{config.run_name}: {result.timesteps} env steps in {result.seconds:.1f} s = "
        f"{result.steps_per_second:.0f} steps/s"
    )
    held_out = result.curve[result.curve.source == "eval"]
    if len(held_out):
        last = held_out.iloc[-1]
        print(
            f"last held-out evaluation ({config.eval_period}): reward/day "
            f"{last.reward_per_day:.2f}, occupied violation rate {last.violation_rate_occupied:.1%}"
            f", {last.energy_kwh_per_day:.1f} kWh/day"
        )
    print("wrote " + ", ".join(str(p) for p in files.values()))
    print(
        f"evaluate: clue-gym evaluate --agent {config.algo} --env {config.env} --period jan "
        f"-O model={files['policy']}"
    )
    return 0


register_command(
    Command(
        "envs",
        "list the registered environment ids, their cities and periods",
        "List the registered environment ids with their cities and the accepted periods.",
        _add_nothing,
        _run_envs,
    )
)
register_command(
    Command(
        "agents",
        "list the registered agents and their options",
        "List the registered agents with a description and their config options (-O KEY=VALUE).",
        _add_nothing,
        _run_agents,
    )
)
register_command(
    Command(
        "evaluate",
        "evaluate one agent on one env and write log, summary and plot",
        "Run an agent for one or more episodes, print the summary metrics (with the building's "
        "default schedule as the comparison baseline) and write <run>.csv (per-step log), "
        "<run>.json (config + metrics) and <run>.png (one-day plot) into --out, where <run> is "
        "{env_id}__{agent}__{period}__{seed}.",
        _add_evaluate,
        _run_evaluate,
    )
)
register_command(
    Command(
        "baselines",
        "the rule-based controllers in the three cities, one table",
        "Evaluate the two rule-based controllers (default-schedule, sinergym-rbc) in Pittsburgh, "
        "Tucson and New York over January and print one table; per-run files and summary.csv go "
        "into --out.",
        _add_baselines,
        _run_baselines,
    )
)
register_command(
    Command(
        "train",
        "train an SB3 agent (ppo, sac, td3) and write it with its learning curves",
        "Train PPO, SAC or TD3 (Stable-Baselines3) on an env: normalised observations, [-1, 1] "
        "actions mapped to °C, training episodes on random days of --train-period, periodic "
        "evaluation on the held-out --eval-period; hyperparameters from "
        "agents/model_free/hyperparams/ALGO.yaml. Writes policy.npz (the policy as plain arrays; "
        "evaluate it with -O model=PATH), agent.zip (model + normalisation, to resume "
        "training; it loads only with -O allow_pickle=true), best_agent.zip, "
        "learning_curve.csv/png and train.json into --out/{env}__{algo}__{seed}/ and prints "
        "the training steps/s.",
        _add_train,
        _run_train,
    )
)


# --------------------------------------------------------------------------- leaderboard, report
# (leaderboard depends on clue_gym, so its module is imported only when the parser is built)


def _add_leaderboard(parser: argparse.ArgumentParser) -> None:
    from leaderboard.cli import add_leaderboard

    add_leaderboard(parser)


def _run_leaderboard(ns: argparse.Namespace) -> int:
    from leaderboard.cli import run_leaderboard

    return run_leaderboard(ns)


def _add_report(parser: argparse.ArgumentParser) -> None:
    from leaderboard.cli import add_report

    add_report(parser)


def _run_report(ns: argparse.Namespace) -> int:
    from leaderboard.cli import run_report

    return run_report(ns)


register_command(
    Command(
        "leaderboard",
        "run a leaderboard suite (quick, paper or a YAML file), resumable, local or on Ray",
        "Run a leaderboard suite: one JSON result (+ compact per-step log) per job in "
        "OUT/<suite>/, finished jobs skipped on rerun, one table per city-period printed and "
        "written as leaderboard.csv/.md. Exit code 1 only if every job of the suite failed. "
        "See leaderboard/README.md.",
        _add_leaderboard,
        _run_leaderboard,
    )
)
register_command(
    Command(
        "report",
        "regenerate a suite's tables and the paper's figures from its job files",
        "Regenerate a suite's tables (leaderboard.csv/.md, Table 2, Table 3) and figures "
        "(violations and energy per city, decision times, a one-day trajectory, the knob sweep "
        "and data-efficiency curves where the suite has those jobs) from OUT/<suite>/.",
        _add_report,
        _run_report,
    )
)


EXAMPLES = """examples:
  clue-gym leaderboard --suite quick --jobs 2   the main job: every agent family, three cities
  clue-gym baselines                 the rule-based controllers alone, three cities, January
  clue-gym envs                      the env ids and their cities
  clue-gym agents                    the agent names and their options
  clue-gym evaluate --agent sinergym-rbc --env CLUE-5Zone-Tucson-v0 --period jul
  clue-gym evaluate --agent default-schedule --period 01-09:1 --out results/
  clue-gym train --algo sac --env CLUE-5Zone-Pittsburgh-v0 --steps 200000 --seed 0 --out models/
  clue-gym report --suite quick      the paper's figures and tables from the job files

Run `clue-gym COMMAND --help` for a command's options."""


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``clue-gym`` parser with one subparser per registered command.

    Args:
        only: build the options of this command alone (the others keep their name and help
            line, so ``clue-gym --help`` is the same); None builds every command's options.
    """
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="clue-gym: a Gymnasium benchmark for safe model-based HVAC control in a "
        "five-zone office building (CLUE). Start with `clue-gym leaderboard --suite quick "
        "--jobs 2` (the README's main job).",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in _COMMANDS.values():
        child = sub.add_parser(command.name, help=command.help, description=command.description)
        if only is None or command.name == only:
            command.add_arguments(child)
        child.set_defaults(_run=command.run, _parser=child)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``clue-gym`` console script; returns the exit code.

    Args:
        argv: the arguments after the program name; None reads ``sys.argv[1:]``.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(only=_command_word(argv))
    ns = parser.parse_args(argv)
    try:
        return int(ns._run(ns))
    except UsageError as error:
        ns._parser.error(str(error))  # prints usage and the message, exits with code 2
    return 2


def _command_word(argv: Sequence[str]) -> str:
    """The subcommand in ``argv``: its first word that is not an option (``clue-gym`` itself
    takes only ``-h``); "" when there is none (argparse then prints the usage error)."""
    return next((word for word in argv if not word.startswith("-")), "")


if __name__ == "__main__":
    sys.exit(main())
