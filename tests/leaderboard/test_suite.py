"""Suites as data: the shipped suites load, mistakes name the key and the fix, keys are stable."""

from __future__ import annotations

import pytest

from leaderboard.suite import Job, SuiteError, load_suite, select_jobs, shipped_suites


def test_shipped_suites_load() -> None:
    assert {"quick", "paper"} <= set(shipped_suites())
    quick = load_suite("quick")
    agents = {j.agent for j in quick.jobs}
    assert {
        "default-schedule",
        "sinergym-rbc",
        "clue",
        "clue-no-cb",
        "de-mbrl",
        "oracle-mpc",
    } <= agents
    assert {j.city for j in quick.jobs} == {"Pittsburgh", "Tucson", "NewYork"}
    paper = load_suite("paper")
    kinds = {j.kind for j in paper.jobs}
    assert kinds == {"episode", "uncertainty", "threshold"}
    assert {j.period for j in paper.jobs if j.kind == "episode"} == {"jan", "jul"}
    clue = [j for j in paper.jobs if j.label == "clue" and j.kind == "episode"]
    assert {j.seed for j in clue} == {0, 1, 2, 3, 4}
    assert len({j.key for j in paper.jobs}) == len(paper.jobs)


@pytest.mark.parametrize(
    ("entries", "message"),
    [
        ("  - agent: clue\n    seed: [1]\n", "unknown key 'seed'; did you mean 'seeds'?"),
        ("  - agent: klue\n", "unknown agent 'klue'"),
        ("  - agent: clue\n    options: {sampels: 10}\n", "unknown agent option 'sampels'"),
        ("  - agent: clue\n    options: {samples: many}\n", "option samples takes a int"),
        ("  - agent: clue\n    cities: [Paris]\n", "unknown city 'Paris'"),
        ("  - agent: clue\n    periods: [13-01:2]\n", "MM-DD:DAYS"),
        ("  - kind: uncertainty\n    agent: clue\n", "takes no agent"),
        ("  - kind: threshold\n    agent: sinergym-rbc\n", "needs a CLUE agent"),
        ("  - kind: episodes\n    agent: clue\n", "kind 'episodes' is not one of"),
        ("  - agent: de-mbrl\n    options: {members: 0}\n", "must be >= 1"),
        ("  - agent: clue\n    tolerance: .nan\n", "tolerance must be a finite number"),
        ("  - agent: clue\n    faults: [sensor-on-fire]\n", "unknown fault scenario"),
        ("  - agent: clue\n    tolerance: .inf\n", "tolerance must be a finite number"),
        ("  - agent: clue\n    tolerance: -0.5\n", "kelvin >= 0"),
    ],
)
def test_mistakes_name_the_entry_and_the_fix(make_suite, entries: str, message: str) -> None:
    path = make_suite("bad", entries)
    with pytest.raises(SuiteError, match="bad.yaml: entries\\[0\\]") as error:
        load_suite(str(path))
    assert message in str(error.value)


def test_a_suite_that_would_explode_is_refused_fast(make_suite, tmp_path) -> None:
    seeds = ", ".join(str(s) for s in range(100))
    sweep = "{" + ", ".join(f"k{i}: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]" for i in range(9)) + "}"
    path = make_suite("huge", f"  - agent: clue\n    seeds: [{seeds}]\n    sweep: {sweep}\n")
    with pytest.raises(SuiteError, match=r"expands to 100,000,000,000 jobs, over the 10,000"):
        load_suite(str(path))  # counted, not built: no memory, no hang
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("name: bomb\nentries: &e [{agent: clue}]\nother: *e\n")
    with pytest.raises(SuiteError, match="bomb.yaml: .*alias"):
        load_suite(str(bomb))
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(SuiteError, match="binary.yaml: not UTF-8 text"):
        load_suite(str(binary))


def test_unknown_suite_lists_the_shipped_ones() -> None:
    with pytest.raises(SuiteError, match="quick"):
        load_suite("no-such-suite")


def test_sweep_expands_and_equal_specs_run_once(make_suite) -> None:
    entries = (
        "  - agent: clue\n"
        "  - agent: clue\n    label: knob\n    sweep: {e_star: [0.3, 1.0, 1.1]}\n"
        "  - agent: clue\n    label: explicit\n    options: {days: 7}\n"
    )
    suite = load_suite(str(make_suite("sweep", entries)))
    # e_star 1.0 and days 7 are the defaults: the same job as the plain entry, run once
    assert [j.label for j in suite.jobs] == ["clue", "knob e_star=0.3", "knob e_star=1.1"]
    assert dict(suite.jobs[1].options) == {"e_star": 0.3}
    assert suite.jobs[1].sweep == (("e_star", 0.3),)
    assert suite.jobs[1].config().e_star == 0.3


def test_key_is_readable_and_content_addressed() -> None:
    job = Job("episode", "de-mbrl", "CLUE-5Zone-Tucson-v0", "01-07:5", 3, (("days", 7),))
    assert job.key.startswith("de-mbrl__Tucson__01-07+5d__s3__")
    same = Job(
        "episode",
        "de-mbrl",
        "CLUE-5Zone-Tucson-v0",
        "01-07:5",
        3,
        (("days", 7),),
        label="another label",
    )
    assert same.key == job.key
    assert (
        Job("episode", "de-mbrl", "CLUE-5Zone-Tucson-v0", "01-07:5", 4, (("days", 7),)).key
        != job.key
    )
    assert job.config().seed == 3  # the job's seed seeds the agent unless options set it


def test_select_jobs_keeps_the_keys_and_matches_every_criterion() -> None:
    paper = load_suite("paper")
    part = select_jobs(paper, ("seed=0", "period=jan", "city=Pittsburgh,CLUE-5Zone-Tucson-v0"))
    assert part.name == paper.name and part.jobs and not paper.only
    assert part.only == ("seed=0", "period=jan", "city=Pittsburgh,CLUE-5Zone-Tucson-v0")
    assert {(j.seed, j.period) for j in part.jobs} == {(0, "jan")}
    assert {j.city for j in part.jobs} == {"Pittsburgh", "Tucson"}
    assert {j.key for j in part.jobs} <= {j.key for j in paper.jobs}  # same files
    expected = [
        j
        for j in paper.jobs
        if j.seed == 0 and j.period == "jan" and j.city in ("Pittsburgh", "Tucson")
    ]
    assert list(part.jobs) == expected  # suite order kept
    # labels match exactly; sweep= picks a sweep's jobs by its field, or none of them
    main = select_jobs(paper, ("label=clue", "seed=1", "city=Tucson", "period=jan"))
    assert {j.label for j in main.jobs} == {"clue"}
    knob = select_jobs(paper, ("sweep=e_star", "seed=1", "city=Tucson"))
    assert {j.label for j in knob.jobs} == {"clue e_star=0.3", "clue e_star=0.5", "clue e_star=1.5"}
    outside = select_jobs(paper, ("sweep=none",))
    assert outside.jobs and not any(j.sweep for j in outside.jobs)
    assert {j.kind for j in select_jobs(paper, ("kind=threshold",)).jobs} == {"threshold"}


@pytest.mark.parametrize(
    ("criteria", "message"),
    [
        (("seeds=0",), "FIELD one of label, agent"),
        (("seed",), "FIELD=VALUE"),
        (("seed=",), "FIELD=VALUE"),
        (("seed=0", "agent=nobody"), "selects none of the"),
    ],
)
def test_select_jobs_mistakes_name_the_fix(criteria: tuple[str, ...], message: str) -> None:
    with pytest.raises(SuiteError, match=message):
        select_jobs(load_suite("paper"), criteria)


_TWO = "  - agent: default-schedule\n  - agent: sinergym-rbc\n"


def test_figures_names_the_labels_the_bars_show(make_suite) -> None:
    path = make_suite("fig", _TWO)
    assert load_suite(str(path)).figure_labels == ()
    path.write_text(path.read_text() + "figures: [sinergym-rbc, default-schedule]\n")
    assert load_suite(str(path)).figure_labels == ("sinergym-rbc", "default-schedule")


@pytest.mark.parametrize(
    ("figures", "message"),
    [
        ("[default-schedul]", "no entry is labelled; did you mean 'default-schedule'?"),
        ("default-schedule", "'figures' must be a non-empty list of labels"),
        ("[]", "'figures' must be a non-empty list of labels"),
        ("[default-schedule, default-schedule]", "names a label twice"),
    ],
)
def test_a_bad_figures_list_names_the_fix(make_suite, figures: str, message: str) -> None:
    path = make_suite("fig", _TWO)
    path.write_text(path.read_text() + f"figures: {figures}\n")
    with pytest.raises(SuiteError, match="fig.yaml: 'figures'") as error:
        load_suite(str(path))
    assert message in str(error.value)
