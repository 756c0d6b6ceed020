"""The packages' arrows run one way: ``leaderboard → clue_gym → agents → envs``.

Every module of the four packages is parsed (``ast``; nothing is imported) and each import is
checked against the rules below: ``import`` and ``from ... import`` at any depth (module level,
inside functions, under ``TYPE_CHECKING``; relative ones resolved), ``importlib.import_module``
/ ``__import__`` with a literal name, and ``"module:attr"`` strings (gymnasium's ``"module:id"``
env ids and entry points, the agent registry's lazy ``"module:Class"`` specs), which import
their module when used. See ``STYLE.md``, "Layout shows the architecture".
"""

from __future__ import annotations

import ast
import functools
import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("envs", "agents", "clue_gym", "leaderboard")  # lowest first

ARROWS = "arrows: leaderboard → clue_gym → agents → envs"
AGENT_FOLDERS = ("agents.clue", "agents.de_mbrl", "agents.oracle", "agents.model_free")
#: (importer prefix, forbidden prefixes, why). A module matches a prefix if it is that module
#: or inside it. Agents built on the planning layer, or beside it, are not imported by it.
RULES: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("envs", ("agents", "clue_gym", "leaderboard"), f"envs is the lowest package ({ARROWS})"),
    ("agents", ("clue_gym", "leaderboard"), f"agents sit below clue_gym ({ARROWS})"),
    ("clue_gym", ("leaderboard",), f"clue_gym sits below leaderboard ({ARROWS})"),
    (
        "agents.planning",
        (*AGENT_FOLDERS, "agents.rule_based"),
        "the shared planning layer sits below the agents that use it",
    ),
    *(
        (
            folder,
            tuple(f for f in AGENT_FOLDERS if f != folder),
            "one agent does not import another; what they share lives in agents/ or "
            "agents/planning/",
        )
        for folder in AGENT_FOLDERS
    ),
    *(
        (shared, AGENT_FOLDERS, "modules shared by the agents import no single agent")
        for shared in ("agents.features", "agents.protocol", "agents.data", "agents.provenance")
    ),
)
#: What agents may import of envs: its public names and layout, the reward and domain rules.
ENVS_PUBLIC = (
    "envs",
    "envs.fingerprint",
    "envs.layout",
    "envs.registration",
    "envs.reward",
    "envs.rules",
)
#: (importer, imported, why): the documented exceptions, each exact.
EXCEPTIONS: frozenset[tuple[str, str]] = frozenset(
    {
        # STYLE.md: the oracle MPC plans on the simulator itself.
        ("agents.oracle", "envs.simulator"),
        # The planning layer's safety fallback is the building's own schedule (CLUE paper).
        ("agents.planning.agent", "agents.rule_based"),
        # The one ``clue-gym`` console script (``clue_gym.cli:main``) offers the ``leaderboard``
        # and ``report`` subcommands, importing leaderboard.cli when it builds its parser. To
        # lift this, leaderboard would register its commands through an entry-point group.
        ("clue_gym.cli", "leaderboard.cli"),
    }
)
#: ``"module:attr"``; the attr may be empty where an f-string goes on (``f"envs:{env_id}"``).
MODULE_ATTR = re.compile(r"([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*):(?:[A-Za-z_][\w.\-]*)?")


@dataclass(frozen=True)
class Import:
    """One import found in a module: where, what it reads like, and the module it loads."""

    path: str  # relative to the tree's root
    line: int
    text: str
    importer: str  # dotted name of the importing module
    imported: str  # dotted name of the imported module


def module_name(root: Path, path: Path) -> str:
    """``envs/kernel.py`` → ``envs.kernel``; ``agents/clue/__init__.py`` → ``agents.clue``."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(root: Path, dotted: str) -> bool:
    base = root.joinpath(*dotted.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def _resolve_from(root: Path, importer: str, is_package: bool, node: ast.ImportFrom) -> list[str]:
    """The modules a ``from ... import`` loads: the module, and each name that is a submodule."""
    module = node.module or ""
    if node.level:
        package = importer.split(".") if is_package else importer.split(".")[:-1]
        package = package[: len(package) - (node.level - 1)]
        module = ".".join([*package, module] if module else package)
    names = [f"{module}.{a.name}" for a in node.names if _is_module(root, f"{module}.{a.name}")]
    return [module, *names]


def _literal_import(node: ast.Call) -> str | None:
    """The literal name of ``importlib.import_module("x")``, ``import_module("x")`` or
    ``__import__("x")``, else None."""
    func = node.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
    if name not in ("import_module", "__import__") or not node.args:
        return None
    first = node.args[0]
    if isinstance(first, ast.Constant) and isinstance(first.value, str):
        return first.value
    return None


def imports_of(root: Path, path: Path) -> list[Import]:
    """Every import of the module at ``path`` (see the module docstring for what counts)."""
    return list(_imports_of_source(root, path, path.read_text()))


@functools.cache  # the repository is scanned by two tests: parse each file once per session
def _imports_of_source(root: Path, path: Path, source: str) -> list[Import]:
    importer = module_name(root, path)
    is_package = path.name == "__init__.py"
    rel = path.relative_to(root).as_posix()
    found: list[Import] = []

    def add(node: ast.stmt | ast.expr, imported: str) -> None:
        text = ast.get_source_segment(source, node) or ast.unparse(node)
        found.append(Import(rel, node.lineno, " ".join(text.split()), importer, imported))

    for node in ast.walk(ast.parse(source, filename=rel)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(node, alias.name)
        elif isinstance(node, ast.ImportFrom):
            for module in _resolve_from(root, importer, is_package, node):
                add(node, module)
        elif isinstance(node, ast.Call) and (name := _literal_import(node)) is not None:
            add(node, name)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = MODULE_ATTR.fullmatch(node.value)
            if match and match.group(1).split(".")[0] in PACKAGES:
                add(node, match.group(1))
    return found


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def violations(root: Path) -> list[str]:
    """One line per import that breaks a rule: ``path:line: `import` — why``."""
    out: list[str] = []
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            for imp in imports_of(root, path):
                if (imp.importer, imp.imported) in EXCEPTIONS:
                    continue
                for importer, forbidden, why in RULES:
                    if _within(imp.importer, importer) and any(
                        _within(imp.imported, f) for f in forbidden
                    ):
                        out.append(
                            f"{imp.path}:{imp.line}: `{imp.text}` — {imp.importer} imports "
                            f"{imp.imported}, but {why}"
                        )
                if (
                    _within(imp.importer, "agents")
                    and _within(imp.imported, "envs")
                    and imp.imported not in ENVS_PUBLIC
                ):
                    out.append(
                        f"{imp.path}:{imp.line}: `{imp.text}` — {imp.importer} reaches into "
                        f"{imp.imported}; agents use envs' public names (export it from "
                        f"envs/__init__.py) or {', '.join(ENVS_PUBLIC[1:])}"
                    )
    return out


def test_the_packages_import_one_way() -> None:
    found = violations(ROOT)
    assert not found, "imports against the arrows:\n" + "\n".join(found)


def test_every_package_is_scanned() -> None:
    counts = {p: sum(1 for _ in (ROOT / p).rglob("*.py")) for p in PACKAGES}
    assert all(n > 1 for n in counts.values()), counts
    # The scan sees the imports this repository is known to make (it is not blind).
    seen = {
        (i.importer, i.imported)
        for p in PACKAGES
        for f in (ROOT / p).rglob("*.py")
        for i in imports_of(ROOT, f)
    }
    assert ("clue_gym.agent", "agents.protocol") in seen
    assert ("agents.planning.agent", "agents.features") in seen
    assert ("clue_gym.agents_registry", "agents.clue.agent") in seen  # a "module:Class" string


# -- the checker fails on planted violations ----------------------------------------------------

CLEAN = {
    "envs/__init__.py": "from envs.layout import N\n",
    "envs/layout.py": "N = 5\n",
    "envs/simulator.py": "",
    "envs/registration.py": 'ENTRY = "envs.layout:N"\n',
    "agents/__init__.py": "from . import features\n",
    "agents/features.py": "from envs import N\nfrom envs.layout import N as M\n",
    "agents/rule_based.py": "import envs\n",
    "agents/planning/__init__.py": "from .agent import Planner\n",
    "agents/planning/agent.py": (
        "from agents.features import N\nfrom agents.rule_based import envs\nclass Planner: ...\n"
    ),
    "agents/clue/__init__.py": "from agents.planning import Planner\n",
    "agents/oracle.py": "from envs.simulator import X\n",
    "clue_gym/__init__.py": 'import agents\nSPEC = "agents.clue:Agent"\n',
    "leaderboard/__init__.py": "import clue_gym\nimport envs\n",
}

PLANTED = {
    # (file, source to append, line of the import in the file, what the message quotes)
    "top-level": ("envs/layout.py", "import clue_gym\n", 2, "import clue_gym"),
    "in a function": (
        "envs/simulator.py",
        "def f():\n    from leaderboard.runner import run\n",
        2,
        "from leaderboard.runner import run",
    ),
    "TYPE_CHECKING": (
        "agents/features.py",
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from clue_gym.agent import A\n",
        5,
        "from clue_gym.agent import A",
    ),
    "relative": ("agents/planning/agent.py", "from ..clue import x\n", 4, "from ..clue import x"),
    "from-package submodule": (
        "agents/planning/__init__.py",
        "from agents import oracle\n",
        2,
        "from agents import oracle",
    ),
    "import_module": (
        "agents/rule_based.py",
        'import importlib\nimportlib.import_module("clue_gym.cli")\n',
        3,
        'importlib.import_module("clue_gym.cli")',
    ),
    "gymnasium module:id": (
        "envs/registration.py",
        'ID = "clue_gym:CLUE-5Zone-Pittsburgh-v0"\n',
        2,
        '"clue_gym:CLUE-5Zone-Pittsburgh-v0"',
    ),
    "gymnasium module:id in an f-string": (
        "envs/layout.py",
        'def f(city):\n    return f"clue_gym:CLUE-5Zone-{city}-v0"\n',
        3,
        'f"clue_gym:CLUE-5Zone-{city}-v0"',
    ),
    "clue_gym to leaderboard": (
        "clue_gym/__init__.py",
        "import leaderboard.suite\n",
        3,
        "import leaderboard.suite",
    ),
    "planning to rule_based, not the fallback": (
        "agents/planning/__init__.py",
        "from agents.rule_based import envs\n",
        2,
        "from agents.rule_based import envs",
    ),
    "agent to agent": (
        "agents/clue/__init__.py",
        "import agents.oracle\n",
        2,
        "import agents.oracle",
    ),
    "envs internals": (
        "agents/rule_based.py",
        "from envs.simulator import X\n",
        2,
        "from envs.simulator import X",
    ),
}


def _tree(root: Path, extra: dict[str, str] | None = None) -> Path:
    for rel, text in CLEAN.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text + (extra or {}).get(rel, ""))
    return root


def test_a_clean_tree_passes(tmp_path: Path) -> None:
    assert violations(_tree(tmp_path)) == []


@pytest.mark.parametrize("kind", sorted(PLANTED))
def test_a_planted_violation_is_named_by_module_line_and_import(tmp_path: Path, kind: str) -> None:
    rel, source, line, quoted = PLANTED[kind]
    found = violations(_tree(tmp_path, {rel: textwrap.dedent(source)}))
    assert len(found) == 1, found
    assert found[0].startswith(f"{rel}:{line}: `{quoted}` — "), found[0]
