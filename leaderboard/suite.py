"""Leaderboard suites: YAML data loaded into frozen :class:`Suite` and :class:`Job` dataclasses.

A suite file (``leaderboard/suites/quick.yaml``, ``paper.yaml``, or any path) reads::

    name: quick                      # the results folder: leaderboard/results/<name>/
    description: one paragraph
    defaults:                        # apply to every entry unless the entry sets them
      cities: [Pittsburgh, Tucson, NewYork]   # city keys or env ids
      periods: ["01-07:5"]           # jan .. dec, year, or MM-DD:DAYS
      seeds: [0]
    entries:
      - agent: clue                  # a registered agent (`clue-gym agents`)
        label: clue                  # the row name in tables (default: the agent)
        options: {samples: 500}      # fields of the agent's config class
        sweep: {e_star: [0.3, 1.1]}  # one job per value (product over keys), label += k=v
        seeds: [0, 1, 2, 3, 4]
      - kind: uncertainty            # Table 2 (options: agents.uncertainty_comparison fields)
      - kind: threshold              # Table 3 (agent clue or clue-no-cb)
        agent: clue
    figures: [clue, default-schedule]  # optional: the labels Fig. 10 and 11 show, in order
                                       # (default: every label outside sweeps)

Each entry expands to one :class:`Job` per city × period × seed × sweep point. A job's
identity is its content (kind, agent, resolved options, env id, period, seed, episodes,
baseline, tolerance; not the label) and the world it runs on (:attr:`Job.world`, the
fingerprint of its city's world): :attr:`Job.key` is a readable prefix plus a hash of both, so
two entries that describe the same job run it once and a result of another world is never
taken for it. Every key, agent, option, city and
period is checked when the suite loads; a mistake raises :class:`SuiteError` naming the file,
the entry and the fix.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeGuard, get_args

from agents.provenance import jsonable
from agents.yaml_data import YAMLDataError, load_yaml_file
from clue_gym.metrics import DEFAULT_TOLERANCE_K, check_tolerance
from envs.fingerprint import WorldFingerprint, world_of

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = [
    "KINDS",
    "SELECT_FIELDS",
    "SUITES_DIR",
    "Job",
    "JobKind",
    "Suite",
    "SuiteError",
    "job_key",
    "load_suite",
    "select_jobs",
    "shipped_suites",
]

SUITES_DIR = Path(__file__).resolve().parent / "suites"
"""The shipped suite files (``<name>.yaml``)."""
JobKind = Literal["episode", "uncertainty", "threshold"]
"""Job kinds: an evaluation episode, a Table 2 seed, a Table 3 agent fit."""
KINDS: tuple[JobKind, ...] = get_args(JobKind)
SELECT_FIELDS = ("label", "agent", "kind", "city", "period", "seed", "sweep")
"""Job fields :func:`select_jobs` filters on (``--only FIELD=V1,V2``)."""
THRESHOLD_AGENTS = ("clue", "clue-no-cb")

_TOP_KEYS = ("name", "description", "defaults", "entries", "figures")
_DEFAULT_KEYS = ("cities", "periods", "seeds", "episodes", "baseline", "tolerance", "faults")
_ENTRY_KEYS = ("kind", "agent", "label", "options", "sweep", *_DEFAULT_KEYS)
_BUILTIN_DEFAULTS: dict[str, Any] = {
    "cities": ["Pittsburgh", "Tucson", "NewYork"],
    "periods": ["jan"],
    "seeds": [0],
    "episodes": 1,
    "baseline": True,
    "tolerance": DEFAULT_TOLERANCE_K,
    "faults": [None],
}
_MONTHS = ("jan", "feb", "mar", "apr", "may", "jun", "jul", "aug", "sep", "oct", "nov", "dec")


MAX_JOBS = 10_000
"""The most jobs a suite may expand to (the paper suite has about 400): a sweep or a list of
seeds that would make more is refused before a job is built, not left to exhaust memory."""


class SuiteError(ValueError):
    """A suite file that does not load; the message names the file, the entry and the fix."""


@dataclass(frozen=True)
class Job:
    """One unit of leaderboard work.

    Attributes:
        kind: ``"episode"`` (evaluate an agent), ``"uncertainty"`` (one seed of the paper's
            Table 2) or ``"threshold"`` (fit a CLUE agent, its Table 3).
        agent: registered agent name (``""`` for ``uncertainty``).
        env_id: registered env id (its city is the job's city).
        period: as in the suite: ``"jan"``, ``"year"`` or ``"MM-DD:DAYS"``.
        seed: episode seed; also the config's ``seed`` field unless ``options`` sets it.
        options: ``(field, value)`` pairs of the config class, sorted, values typed; a value
            equal to the field's default is dropped, so stating a default changes nothing.
        label: the row name in tables and figures (not part of the identity).
        sweep: the ``(field, value)`` sweep point the job came from (``()`` for none; not
            part of the identity): Fig. 10 and 11 show only jobs outside sweeps.
        episodes: episodes per evaluation.
        baseline: run the DefaultSchedule for the ``*_vs_default`` comparison.
        tolerance: comfort tolerance, K.
        faults: the fault scenario the env runs with (:data:`envs.faults.FAULT_SCENARIOS`;
            None: none, and then not part of the spec, so fault-free keys are unchanged).
    """

    kind: JobKind
    agent: str
    env_id: str
    period: str
    seed: int
    options: tuple[tuple[str, Any], ...] = ()
    label: str = ""
    sweep: tuple[tuple[str, Any], ...] = ()
    episodes: int = 1
    baseline: bool = True
    tolerance: float = DEFAULT_TOLERANCE_K
    faults: str | None = None

    @property
    def city(self) -> str:
        """The weather city of :attr:`env_id`."""
        from clue_gym.registration import CITY_OF_ID

        return CITY_OF_ID[self.env_id]

    def spec(self) -> dict[str, Any]:
        """The job's identity as JSON-ready data (everything but the label and sweep)."""
        out = dataclasses.asdict(self)
        out.pop("label")
        out.pop("sweep")
        if out["faults"] is None:
            out.pop("faults")
        out["options"] = {k: jsonable(v) for k, v in self.options}
        return out

    @property
    def world(self) -> WorldFingerprint:
        """The world the job runs on: :func:`envs.world_of` its env id (the RC world of its
        city, or EnergyPlus's)."""
        return world_of(self.env_id)

    @property
    def key(self) -> str:
        """``{agent}__{city}__{period}__s{seed}__{hash}``: the job's file name, unique per spec
        and world (the hash covers :meth:`spec` and :attr:`world`'s digest)."""
        return self.key_in(self.world.digest)

    def key_in(self, world_digest: str | None) -> str:
        """The job's key in the world of digest ``world_digest`` (see :func:`job_key`)."""
        return job_key(self.spec(), world_digest)

    def config(self) -> Any:
        """The config dataclass this job runs with (options applied, seed filled in)."""
        cls = _config_cls(self.kind, self.agent)
        values = dict(self.options)
        if self.kind == "uncertainty":
            values["seeds"] = (self.seed,)
        elif "seed" in {f.name for f in dataclasses.fields(cls)}:
            values.setdefault("seed", self.seed)
        return cls(**values)


def job_key(spec: Mapping[str, Any], world_digest: str | None) -> str:
    """The key of the job of :meth:`Job.spec` ``spec`` in the world of digest ``world_digest``.

    ``{agent}__{city}__{period}__s{seed}__{hash}``, the hash over the spec and the world's
    digest. ``world_digest=None`` gives the key job files had before World v1 (the spec alone):
    ``leaderboard.stamp_world`` renames such files once it has verified their world.
    """
    from clue_gym.registration import CITY_OF_ID

    identity = dict(spec) if world_digest is None else {**spec, "world": world_digest}
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:10]
    kind, agent, period = str(spec["kind"]), str(spec["agent"]), str(spec["period"])
    who = agent if kind == "episode" else f"{kind}-{agent}".rstrip("-")
    period = period.replace(":", "+") + ("d" if ":" in period else "")
    prefix = f"{who}__{CITY_OF_ID[spec['env_id']]}__{period}__s{spec['seed']}"
    return f"{re.sub(r'[^A-Za-z0-9_.+-]', '-', prefix)}__{digest}"


@dataclass(frozen=True)
class Suite:
    """A loaded suite: its name (the results folder), description, source and jobs; ``only``
    holds the :func:`select_jobs` criteria that cut ``jobs`` from the file's (``()``: all)."""

    name: str
    description: str
    path: Path
    jobs: tuple[Job, ...]
    only: tuple[str, ...] = ()
    figure_labels: tuple[str, ...] = ()
    """The labels Fig. 10 and 11 show, in order (the file's ``figures``; ``()``: every label
    outside sweeps). A suite that keeps earlier settings' rows for its tables names its
    current agents here, so the bars stay readable."""


def select_jobs(suite: Suite, criteria: tuple[str, ...]) -> Suite:
    """The suite restricted to the jobs matching every ``FIELD=V1,V2,...`` criterion.

    A part of a suite (``seed=0``, ``period=jan``, ``label=clue,oracle-mpc (upper bound)``)
    runs into the same results folder under the same job keys, so running the whole suite
    later skips what the part finished. A label matches exactly (a sweep's jobs are labelled
    ``clue e_star=0.3``, ...); ``sweep`` is the swept field's name, or ``none`` for the jobs
    outside sweeps; a city is a city key (``Pittsburgh``) or its env id.

    Raises:
        SuiteError: a criterion that is not ``FIELD=VALUES`` with a field of
            :data:`SELECT_FIELDS`, or criteria that select no job.
    """
    from clue_gym.registration import CITY_OF_ID

    jobs = list(suite.jobs)
    for criterion in criteria:
        field_name, sep, values_text = criterion.partition("=")
        field_name = field_name.strip()
        values = {v.strip() for v in values_text.split(",") if v.strip()}
        if not sep or field_name not in SELECT_FIELDS or not values:
            raise SuiteError(
                f"--only {criterion!r}: write FIELD=VALUE[,VALUE...] with FIELD one of "
                f"{', '.join(SELECT_FIELDS)} (e.g. --only seed=0 --only period=jan)"
            )

        def value_of(job: Job, name: str = field_name) -> set[str]:
            if name == "city":
                return {job.city, job.env_id, CITY_OF_ID.get(job.env_id, "")}
            if name == "sweep":
                return {k for k, _ in job.sweep} or {"none"}
            return {str(getattr(job, name))}

        jobs = [job for job in jobs if value_of(job) & values]
    if not jobs:
        raise SuiteError(
            f"--only {' '.join(criteria)} selects none of the {len(suite.jobs)} jobs of suite "
            f"{suite.name!r}; check the values against its file ({suite.path})"
        )
    return dataclasses.replace(suite, jobs=tuple(jobs), only=suite.only + tuple(criteria))


def shipped_suites() -> tuple[str, ...]:
    """Names of the suites in :data:`SUITES_DIR`."""
    return tuple(sorted(p.stem for p in SUITES_DIR.glob("*.yaml")))


def suite_path(name_or_path: str) -> Path:
    """The YAML file of a shipped suite name, or the given path.

    Raises:
        SuiteError: neither a shipped name nor an existing file.
    """
    if name_or_path in shipped_suites():
        return SUITES_DIR / f"{name_or_path}.yaml"
    path = Path(name_or_path)
    if path.is_file():
        return path
    raise SuiteError(
        f"no suite {name_or_path!r}: give a shipped suite ({', '.join(shipped_suites())}) or "
        f"the path of a suite YAML file"
    )


def load_suite(name_or_path: str) -> Suite:
    """Load and validate a suite (see the module docstring for the format).

    Raises:
        SuiteError: a bad key, agent, option, city, period or value (the message says which).
    """
    path = suite_path(name_or_path)
    where = path.name
    try:
        data = load_yaml_file(path)
    except YAMLDataError as error:
        raise SuiteError(str(error)) from None
    except OSError as error:
        raise SuiteError(
            f"{where}: cannot be read ({error.strerror}); give a readable file"
        ) from None
    if not isinstance(data, Mapping):
        raise SuiteError(f"{where}: the top level must be a mapping with keys {_TOP_KEYS}")
    _check_keys(data, _TOP_KEYS, where)
    name = str(data.get("name", path.stem))
    if not re.fullmatch(r"[A-Za-z0-9_-]+", name):
        raise SuiteError(
            f"{where}: name {name!r} must be letters, digits, '-' or '_' "
            "(it names the results folder)"
        )
    defaults = dict(_BUILTIN_DEFAULTS)
    given = data.get("defaults") or {}
    _check_mapping(given, "defaults", where)
    _check_keys(given, _DEFAULT_KEYS, f"{where}: defaults")
    defaults.update(given)
    entries = data.get("entries")
    if not isinstance(entries, list) or not entries:
        raise SuiteError(
            f"{where}: 'entries' must be a non-empty list of jobs "
            "(each a mapping with at least 'agent' or 'kind')"
        )
    jobs: dict[str, Job] = {}
    for i, entry in enumerate(entries):
        for job in _expand(entry, defaults, f"{where}: entries[{i}]", MAX_JOBS - len(jobs)):
            jobs.setdefault(job.key, job)  # the same spec twice runs once (first label wins)
    figures = _figure_labels(data.get("figures"), {job.label for job in jobs.values()}, where)
    return Suite(
        name, str(data.get("description", "")).strip(), path, tuple(jobs.values()), (), figures
    )


# --------------------------------------------------------------------------- validation


def _figure_labels(value: Any, labels: set[str], where: str) -> tuple[str, ...]:
    """The ``figures`` list: labels of the suite's jobs, each once."""
    if value is None:
        return ()
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise SuiteError(
            f"{where}: 'figures' must be a non-empty list of labels (the rows Fig. 10 and 11 "
            f"show), got {value!r}"
        )
    for label in value:
        if label not in labels:
            close = difflib.get_close_matches(label, sorted(labels), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise SuiteError(
                f"{where}: 'figures' names {label!r}, which no entry is labelled{hint}"
            )
    if len(set(value)) != len(value):
        raise SuiteError(f"{where}: 'figures' names a label twice; name each once")
    return tuple(value)


def _check_mapping(value: Any, what: str, where: str) -> None:
    if not isinstance(value, Mapping):
        raise SuiteError(f"{where}: '{what}' must be a mapping, got {type(value).__name__}")


def _check_keys(mapping: Mapping[str, Any], valid: tuple[str, ...], where: str) -> None:
    for key in mapping:
        if key not in valid:
            close = difflib.get_close_matches(str(key), valid, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise SuiteError(f"{where}: unknown key {key!r}{hint} (valid keys: {', '.join(valid)})")


def _as_list(value: Any, what: str, where: str) -> list[Any]:
    values = value if isinstance(value, list) else [value]
    if not values:
        raise SuiteError(f"{where}: '{what}' is empty; give at least one value")
    return values


def _expand(entry: Any, defaults: Mapping[str, Any], where: str, room: int) -> list[Job]:
    """The jobs of one entry: cities × periods × seeds × sweep points, at most ``room``."""
    _check_mapping(entry, "entries[i]", where)
    _check_keys(entry, _ENTRY_KEYS, where)
    kind = str(entry.get("kind", "episode"))
    if not _is_kind(kind):
        raise SuiteError(f"{where}: kind {kind!r} is not one of {KINDS}")
    agent = _check_agent(kind, entry.get("agent"), where)
    values = {k: entry.get(k, defaults[k]) for k in _DEFAULT_KEYS}
    env_ids = [_env_id(c, where) for c in _as_list(values["cities"], "cities", where)]
    periods = [_period(p, kind, where) for p in _as_list(values["periods"], "periods", where)]
    seeds = [_int(s, "seeds", where) for s in _as_list(values["seeds"], "seeds", where)]
    scenarios = [_scenario(f, where) for f in _as_list(values["faults"], "faults", where)]
    options = entry.get("options") or {}
    _check_mapping(options, "options", where)
    sweep = entry.get("sweep") or {}
    _check_mapping(sweep, "sweep", where)
    count = len(env_ids) * len(periods) * len(seeds) * len(scenarios)
    for k, v in sweep.items():
        count *= len(_as_list(v, f"sweep.{k}", where))
    if count > room:
        raise SuiteError(
            f"{where}: expands to {count:,} jobs, over the {MAX_JOBS:,} a suite may hold "
            f"(with the entries before it); split it into smaller suites or shorten its lists"
        )
    points = [
        dict(zip(sweep, combo, strict=True))
        for combo in itertools.product(
            *(_as_list(v, f"sweep.{k}", where) for k, v in sweep.items())
        )
    ]
    default_label = agent if kind == "episode" else f"{kind} {agent}".strip()
    base_label = str(entry.get("label", default_label))
    jobs = []
    for point in points:
        typed = _typed_options(kind, agent, {**options, **point}, where)
        suffix = " ".join(f"{k}={v}" for k, v in point.items())
        label = f"{base_label} {suffix}".strip()
        for env_id, period, seed, scenario in itertools.product(env_ids, periods, seeds, scenarios):
            job = Job(
                kind,
                agent,
                env_id,
                period,
                seed,
                typed,
                label,
                tuple(point.items()),
                _int(values["episodes"], "episodes", where),
                _bool(values["baseline"], "baseline", where),
                _tolerance(values["tolerance"], where),
                scenario,
            )
            try:
                job.config()
            except (TypeError, ValueError) as error:
                raise SuiteError(f"{where}: {error}") from None
            jobs.append(job)
    return jobs


def _is_kind(kind: str) -> TypeGuard[JobKind]:
    return kind in KINDS


def _check_agent(kind: str, agent: Any, where: str) -> str:
    from clue_gym.agents_registry import UnknownAgentError, agent_spec

    if kind == "uncertainty":
        if agent:
            raise SuiteError(
                f"{where}: an uncertainty job takes no agent (it trains DE, GP and "
                "GP-M itself); remove 'agent'"
            )
        return ""
    if not agent:
        raise SuiteError(f"{where}: a {kind} job needs 'agent' (`clue-gym agents` lists them)")
    try:
        agent_spec(str(agent))
    except UnknownAgentError as error:
        raise SuiteError(f"{where}: {error}") from None
    if kind == "threshold" and agent not in THRESHOLD_AGENTS:
        raise SuiteError(
            f"{where}: a threshold job needs a CLUE agent "
            f"({', '.join(THRESHOLD_AGENTS)}), got {agent!r}"
        )
    return str(agent)


def _config_cls(kind: str, agent: str) -> type[DataclassInstance]:
    if kind == "uncertainty":
        from agents.uncertainty_comparison import ComparisonConfig

        return ComparisonConfig
    from clue_gym.agents_registry import agent_spec

    return agent_spec(agent).resolve_config_cls()


def _typed_options(
    kind: str, agent: str, options: Mapping[str, Any], where: str
) -> tuple[tuple[str, Any], ...]:
    """Options parsed by the config class's field types (``parse_options``), sorted."""
    from clue_gym.config_args import parse_options

    cls = _config_cls(kind, agent)
    if kind == "uncertainty" and "seeds" in options:
        raise SuiteError(
            f"{where}: set the uncertainty job's seeds with the entry's 'seeds' "
            "(one job per seed), not options.seeds"
        )
    items = [f"{k}={_text(v)}" for k, v in options.items()]
    try:
        config = parse_options(cls, items)
    except (TypeError, ValueError) as error:
        raise SuiteError(f"{where}: options: {error}") from None
    defaults = cls()
    return tuple(
        sorted(
            (str(k), getattr(config, str(k)))
            for k in options
            if getattr(config, str(k)) != getattr(defaults, str(k))
        )
    )


def _text(value: Any) -> str:
    """A YAML value in the ``KEY=VALUE`` text form :func:`parse_options` reads."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return ",".join(_text(v) for v in value)
    return str(value)


def _env_id(city: Any, where: str) -> str:
    from clue_gym.registration import CITY_OF_ID

    by_city: dict[str, str] = {}
    for env_id, name in CITY_OF_ID.items():  # a city's name is its RC world's id (the first)
        by_city.setdefault(name.lower(), env_id)
    text = str(city)
    if text in CITY_OF_ID:
        return text
    if text.lower() in by_city:
        return by_city[text.lower()]
    raise SuiteError(
        f"{where}: unknown city {text!r}; valid: "
        f"{', '.join(dict.fromkeys(CITY_OF_ID.values()))} or an env id ({', '.join(CITY_OF_ID)})"
    )


def _period(period: Any, kind: str, where: str) -> str:
    from clue_gym.harness import parse_period

    text = str(period).strip().lower()
    try:
        parse_period(text)
    except ValueError as error:
        raise SuiteError(f"{where}: {error}") from None
    if kind == "uncertainty" and text not in _MONTHS:
        raise SuiteError(
            f"{where}: an uncertainty job's period is a month (jan .. dec), got {text!r}"
        )
    return text


def _int(value: Any, what: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SuiteError(f"{where}: '{what}' takes integers, got {value!r}")
    return value


def _float(value: Any, what: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SuiteError(f"{where}: '{what}' takes a number, got {value!r}")
    return float(value)


def _scenario(value: Any, where: str) -> str | None:
    from envs.faults import FAULT_SCENARIOS

    if value is None or value in FAULT_SCENARIOS:
        return value
    raise SuiteError(
        f"{where}: unknown fault scenario {value!r}; known: null (none), "
        f"{', '.join(FAULT_SCENARIOS)}"
    )


def _tolerance(value: Any, where: str) -> float:
    try:
        return check_tolerance(_float(value, "tolerance", where))
    except ValueError as error:
        raise SuiteError(f"{where}: {error}") from None


def _bool(value: Any, what: str, where: str) -> bool:
    if not isinstance(value, bool):
        raise SuiteError(f"{where}: '{what}' takes true or false, got {value!r}")
    return value
