"""Every shell and Python block of README.md and leaderboard/README.md runs as written.

Each fenced ``bash`` block's commands run one by one in a scratch folder (so what they write
lands there, never in the checkout), each ``python`` block is executed, and the YAML example
of a suite is the ``my_suite.yaml`` the leaderboard block loads. A command that takes minutes
or hours as written runs with a tiny budget instead, by the rewrites in :data:`TINY` (each
keeps the command's program and options and only shrinks what it does); the two blocks of
"Two commands for a fresh machine" are what ``.ci/run`` runs, so they are not run here.
Commands that install packages are not run, nor the Ray ones where Ray is not installed.
"""

from __future__ import annotations

import importlib.util
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ("README.md", "leaderboard/README.md")
FENCE = re.compile(
    r"(?:<!-- (?P<marker>[\w:-]+) -->\n)?^```(?P<lang>\w+)\n(?P<body>.*?)^```", re.M | re.S
)

#: (pattern, replacement) rewrites for a tiny budget, applied in order to each command.
TINY: tuple[tuple[str, str], ...] = (
    # the quick suite as one job (enough for `report` to draw from); any other suite: estimate
    (
        r"^(clue-gym leaderboard --suite quick\b.*)$",
        r"\1 --only agent=default-schedule city=Tucson",
    ),
    (r"^(clue-gym leaderboard (?!--suite quick)(?!.*--estimate).*)$", r"\1 --estimate"),
    (r"--period jan\b", "--period 01-09:1"),
    (r"--steps 200000\b", "--steps 256"),
    (r"^(python -m agents\.clue\.bench\b.*)$", r"\1 --decisions 3 --baseline-decisions 1 --points"),
    (r"^(python -m agents\.clue\.meta_kernel)$", r"\1 --iterations 2"),
    (r"^(python -m agents\.model_free\.bench)$", r"\1 --steps 128 --algos ppo"),
)


def _blocks() -> list[tuple[str, str, str, str | None]]:
    """``(doc:line, language, body, marker)`` of every fenced block."""
    found = []
    for doc in DOCS:
        text = (ROOT / doc).read_text()
        for m in FENCE.finditer(text):
            line = text[: m.start("lang")].count("\n") + 1
            found.append((f"{doc}:{line}", m["lang"], m["body"], m["marker"]))
    return found


BLOCKS = _blocks()
SHELL = [b for b in BLOCKS if b[1] == "bash" and not (b[3] or "").startswith("ci:")]
PYTHON = [b for b in BLOCKS if b[1] == "python"]
(SUITE_EXAMPLE,) = [b[2] for b in BLOCKS if b[1] == "yaml" and "name: my_suite" in b[2]]


def tiny(command: str) -> str:
    """``command`` with the :data:`TINY` rewrites applied."""
    for pattern, replacement in TINY:
        command = re.sub(pattern, replacement, command)
    return command


def _commands(body: str) -> list[str]:
    """The commands of a shell block, comments dropped (``shlex`` keeps quoted ``#``)."""
    return [
        " ".join(shlex.quote(w) for w in shlex.split(line, comments=True))
        for line in body.splitlines()
        if shlex.split(line, comments=True)
    ]


def test_the_docs_have_the_blocks_this_test_runs() -> None:
    assert len(SHELL) >= 5 and len(PYTHON) >= 1
    assert {b[3] for b in BLOCKS if b[3]} == {"ci:install-and-run", "ci:test"}


#: Blocks whose commands take minutes even with the tiny budget (fits, training, benches):
#: they run with the ``slow`` marker.
HEAVY = ("agents.clue.bench", "agents.clue.meta_kernel", "clue-gym train")


@pytest.mark.parametrize(
    ("where", "body"),
    [
        pytest.param(b[0], b[2], id=b[0], marks=[pytest.mark.slow] * any(h in b[2] for h in HEAVY))
        for b in SHELL
    ],
)
def test_shell_block_runs(where: str, body: str, tmp_path: Path) -> None:
    (tmp_path / "my_suite.yaml").write_text(SUITE_EXAMPLE)
    for command in _commands(body):
        if command.startswith("pip install"):
            continue  # installs: .ci/run's fresh virtualenv does that
        if "--backend ray" in command and importlib.util.find_spec("ray") is None:
            continue  # the Ray extra is not installed here
        run = subprocess.run(
            tiny(command), shell=True, cwd=tmp_path, capture_output=True, text=True, timeout=600
        )
        assert run.returncode == 0, (
            f"{where}: `{tiny(command)}` exited {run.returncode}:\n{run.stderr[-2000:]}"
        )


@pytest.mark.parametrize(
    ("where", "body"), [(b[0], b[2]) for b in PYTHON], ids=[b[0] for b in PYTHON]
)
def test_python_block_runs(where: str, body: str, tmp_path: Path) -> None:
    from envs.weather import city_epw

    code = body.replace("path/to/any.epw", str(city_epw("Tucson")))
    script = tmp_path / "block.py"
    script.write_text(code)
    run = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, f"{where}:\n{run.stderr[-2000:]}"


def test_tiny_rewrites_keep_program_and_options() -> None:
    assert tiny("clue-gym leaderboard --suite paper --jobs 2") == (
        "clue-gym leaderboard --suite paper --jobs 2 --estimate"
    )
    assert tiny("clue-gym leaderboard --suite paper --estimate").count("--estimate") == 1
    assert tiny("clue-gym evaluate --agent clue --period jan").endswith("--period 01-09:1")
    assert tiny("clue-gym leaderboard --suite quick --jobs 2").endswith("city=Tucson")
