"""envs.rules: each domain rule written once, and nowhere else.

The rules (time step, comfort band, setpoint range, midpoint rule) are checked for what they
say, for agreeing with the copies that other modules still keep until the lead merges them,
and by a scan of the four packages' sources for the rules written again.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
import torch

from envs import five_zone_env as env_module
from envs import kernel, layout, reward, rules, simulator
from envs.rules import (
    DAYS_PER_YEAR,
    SETPOINT_HIGH,
    SETPOINT_LOW,
    STEP_HOURS,
    STEP_KWH_PER_W,
    STEP_SECONDS,
    STEPS_PER_DAY,
    STEPS_PER_HOUR,
    SUMMER_BAND,
    SUMMER_MONTHS,
    WINTER_BAND,
    YEAR_STEPS,
    comfort_band,
    hemisphere_of,
    is_summer,
    resolve_setpoint_conflicts,
)

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("envs", "agents", "clue_gym", "leaderboard")


# -- the constants -----------------------------------------------------------------------------
def test_the_time_constants_agree() -> None:
    assert STEPS_PER_DAY == 24 * STEPS_PER_HOUR
    assert STEPS_PER_DAY * DAYS_PER_YEAR == YEAR_STEPS == 35040
    assert STEP_HOURS * STEPS_PER_HOUR == 1.0
    assert STEP_SECONDS == 3600.0 * STEP_HOURS == 900.0
    assert STEP_KWH_PER_W * 1000.0 == STEP_HOURS
    assert SETPOINT_LOW < WINTER_BAND[0] < SUMMER_BAND[1] < SETPOINT_HIGH
    assert WINTER_BAND[0] < WINTER_BAND[1] and SUMMER_BAND[0] < SUMMER_BAND[1]


# Names other modules still define themselves until the lead switches them to envs.rules /
# envs.reward (a name that is gone, or imported from the rule's home, passes too).
COPIES = [
    (simulator, "STEPS_PER_HOUR", STEPS_PER_HOUR),
    (simulator, "YEAR_STEPS", YEAR_STEPS),
    (simulator, "WINTER_BAND", WINTER_BAND),
    (simulator, "SUMMER_BAND", SUMMER_BAND),
    (simulator, "LAMBDA_E", reward.LAMBDA_E),
    (simulator, "LAMBDA_T", reward.LAMBDA_T),
    (env_module, "REWARD_WEIGHTS", dict(reward.REWARD_WEIGHTS)),
    (kernel, "STEP_SECONDS", STEP_SECONDS),
    (kernel, "STEP_KWH_PER_W", STEP_KWH_PER_W),
    (layout, "SETPOINT_LOW", SETPOINT_LOW),
    (layout, "SETPOINT_HIGH", SETPOINT_HIGH),
]


@pytest.mark.parametrize(
    ("module", "name", "value"), COPIES, ids=lambda x: getattr(x, "__name__", None)
)
def test_the_remaining_copies_agree_with_the_rule(module, name: str, value) -> None:
    if not hasattr(module, name):
        pytest.skip(f"{module.__name__}.{name} is gone")
    found = getattr(module, name)
    assert (dict(found) if name == "REWARD_WEIGHTS" else found) == value


def test_reward_reexports_the_comfort_band_and_owns_its_constants() -> None:
    assert reward.comfort_band is comfort_band
    assert reward.SUMMER_BAND is SUMMER_BAND and reward.WINTER_BAND is WINTER_BAND
    assert reward.LAMBDA_E == 1e-4 and reward.LAMBDA_T == 1.0
    assert dict(reward.REWARD_WEIGHTS) == {"clue": (0.1, 1.0), "sinergym": (0.5, 0.5)}
    with pytest.raises(TypeError):
        reward.REWARD_WEIGHTS["clue"] = (1.0, 1.0)  # type: ignore[index]


# -- the comfort band --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("month", "summer"), [(1, False), (5, False), (6, True), (7, True), (9, True), (10, False)]
)
def test_comfort_band_at_the_season_edges(month: int, summer: bool) -> None:
    low, high = comfort_band(month)
    assert (float(low), float(high)) == (SUMMER_BAND if summer else WINTER_BAND)
    assert bool(is_summer(month)) is summer
    assert bool(is_summer(float(month))) is summer  # the observation carries month as a float


@pytest.mark.parametrize(
    ("month", "summer"), [(11, False), (12, True), (1, True), (3, True), (4, False), (7, False)]
)
def test_south_of_the_equator_summer_is_december_to_march(month: int, summer: bool) -> None:
    low, high = comfort_band(month, "south")
    assert (float(low), float(high)) == (SUMMER_BAND if summer else WINTER_BAND)
    assert bool(is_summer(float(month), "south")) is summer
    assert is_summer(np.arange(1, 13), "south").sum() == is_summer(np.arange(1, 13)).sum() == 4


def test_the_hemisphere_is_the_sign_of_the_latitude_and_checked() -> None:
    assert (hemisphere_of(40.35), hemisphere_of(-33.9), hemisphere_of(0.0)) == (
        "north",
        "south",
        "north",
    )
    with pytest.raises(ValueError, match="hemisphere must be one of"):
        comfort_band(1, "east")


def test_comfort_band_keeps_the_shape() -> None:
    months = np.arange(1, 13).reshape(3, 4)
    low, high = comfort_band(months)
    assert low.shape == high.shape == (3, 4)
    summer = (months >= SUMMER_MONTHS[0]) & (months <= SUMMER_MONTHS[1])
    assert summer.sum() == 4  # June .. September
    np.testing.assert_array_equal(low, np.where(summer, 23.0, 20.0))
    np.testing.assert_array_equal(high, np.where(summer, 26.0, 23.5))


def test_sinergym_rbc_follows_the_comfort_band() -> None:
    from agents.rule_based import SinergymRBC

    assert SinergymRBC.SUMMER == SUMMER_BAND and SinergymRBC.WINTER == WINTER_BAND


# -- the midpoint rule -------------------------------------------------------------------------
def _setpoints(dtype: type, n: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    heating = rng.uniform(SETPOINT_LOW, SETPOINT_HIGH, (n, 5)).astype(dtype)
    cooling = rng.uniform(SETPOINT_LOW, SETPOINT_HIGH, (n, 5)).astype(dtype)
    cooling[:50] = heating[:50]  # ties are not conflicts
    return heating, cooling


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_midpoint_rule_numpy_and_torch_agree_bit_for_bit(dtype: type) -> None:
    heating, cooling = _setpoints(dtype)
    h_np, c_np = resolve_setpoint_conflicts(heating, cooling)
    h_t, c_t = resolve_setpoint_conflicts(
        torch.from_numpy(heating), torch.from_numpy(cooling), where=torch.where
    )
    assert h_np.dtype == dtype and h_t.dtype == torch.from_numpy(heating).dtype
    np.testing.assert_array_equal(h_t.numpy(), h_np)
    np.testing.assert_array_equal(c_t.numpy(), c_np)
    conflict = heating > cooling
    assert 0 < conflict.sum() < conflict.size
    # Non-conflicting zones keep their setpoints bit for bit; conflicting ones meet.
    assert (h_np[~conflict].view(np.uint8) == heating[~conflict].view(np.uint8)).all()
    assert (c_np[~conflict].view(np.uint8) == cooling[~conflict].view(np.uint8)).all()
    np.testing.assert_array_equal(h_np[conflict], c_np[conflict])
    assert (h_np <= c_np).all()
    assert (cooling[conflict] < h_np[conflict]).all() and (h_np[conflict] < heating[conflict]).all()


def test_midpoint_rule_is_what_mppi_applied_before() -> None:
    """MPPI's samples go through the rule on tensor slices; its decisions stay identical to the
    inline code it replaced (kept here, in the test, as the reference)."""
    heating, cooling = _setpoints(np.float32)
    actions = torch.from_numpy(np.concatenate([heating, cooling], axis=1))
    h, k = torch.arange(5), torch.arange(5, 10)
    old = actions.clone()
    heat, cool = old[..., h], old[..., k]
    mid = 0.5 * (heat + cool)
    conflict = heat > cool
    old[..., h] = torch.where(conflict, mid, heat)
    old[..., k] = torch.where(conflict, mid, cool)
    new = actions.clone()
    new[..., h], new[..., k] = resolve_setpoint_conflicts(new[..., h], new[..., k], torch.where)
    assert torch.equal(new, old)


def test_midpoint_rule_agrees_with_the_kernels_compiled_loop() -> None:
    if not hasattr(kernel, "resolve_setpoints"):
        pytest.skip("envs.kernel.resolve_setpoints was renamed; point this test at its loop")
    heating, cooling = _setpoints(np.float64, n=200)
    want_h, want_c = resolve_setpoint_conflicts(heating, cooling)
    hsp, csp = np.empty(5), np.empty(5)
    for i in range(len(heating)):
        n = kernel.resolve_setpoints(np.concatenate([heating[i], cooling[i]]), hsp, csp)
        assert n == int((heating[i] > cooling[i]).sum())
        np.testing.assert_array_equal(hsp, want_h[i])
        np.testing.assert_array_equal(csp, want_c[i])


def test_data_tools_apply_the_rule() -> None:
    from agents.data import applied_action
    from envs.energyplus.setpoints import SetpointSchedule

    heating, cooling = _setpoints(np.float64, n=96)
    action = np.concatenate([heating, cooling], axis=1)
    want_h, want_c = resolve_setpoint_conflicts(heating, cooling)
    got = applied_action(action)
    np.testing.assert_array_equal(got, np.concatenate([want_h, want_c], 1).astype(np.float32))
    schedule = SetpointSchedule.from_actions(action, start_step=STEPS_PER_DAY)
    window = slice(STEPS_PER_DAY, 2 * STEPS_PER_DAY)
    np.testing.assert_array_equal(schedule.heating[window], want_h)
    np.testing.assert_array_equal(schedule.cooling[window], want_c)


# -- written once ------------------------------------------------------------------------------
# Files other helpers of issue #14 own and are moving to envs.rules; the lead removes each entry
# when its branch is merged (the stale-entry test below says which). envs/rules.py is the home.
ALLOWED: dict[str, str] = {
    "envs/rules.py": "the rules' home",
    "envs/kernel.py": "STEP_SECONDS literal; the compiled midpoint loop (checked above)",
}
STEP_LITERALS = {96: "steps per day", 35040: "steps per year", 900: "seconds per step"}
BANDS = {(23.0, 26.0): "summer comfort band", (20.0, 23.5): "winter comfort band"}


def _number(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.Constant)
        and isinstance(node.value, int | float)
        and not isinstance(node.value, bool)
    )


def _midpoints(scope: ast.AST) -> list[tuple[int, str]]:
    """``0.5 * (x + y)`` together with ``x > y`` (or ``x < y``) in the same function: the
    heating-above-cooling rule (a bisection's ``0.5 * (lo + hi)`` has no such comparison)."""
    mids: dict[frozenset[str], int] = {}
    compared: set[frozenset[str]] = set()
    for n in ast.walk(scope):
        if isinstance(n, ast.BinOp) and isinstance(n.op, ast.Mult):
            for half, other in ((n.left, n.right), (n.right, n.left)):
                if (
                    isinstance(half, ast.Constant)
                    and half.value == 0.5
                    and isinstance(other, ast.BinOp)
                    and isinstance(other.op, ast.Add)
                ):
                    mids[frozenset((ast.unparse(other.left), ast.unparse(other.right)))] = n.lineno
        if isinstance(n, ast.Compare) and len(n.ops) == 1 and isinstance(n.ops[0], ast.Gt | ast.Lt):
            compared.add(frozenset((ast.unparse(n.left), ast.unparse(n.comparators[0]))))
    return [(line, f"midpoint rule of {sorted(k)}") for k, line in mids.items() if k in compared]


def _summer_months(node: ast.AST) -> bool:
    """``(m >= 6) & (m <= 9)``: the summer season written out."""
    if not (isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitAnd)):
        return False
    bounds = set()
    for side in (node.left, node.right):
        if isinstance(side, ast.Compare) and len(side.ops) == 1 and _number(side.comparators[0]):
            bounds.add((type(side.ops[0]), side.comparators[0].value))  # type: ignore[attr-defined]
    return {(ast.GtE, 6), (ast.LtE, 9)} <= bounds


def rule_copies(source: str) -> list[tuple[int, str]]:
    """Where ``source`` writes a domain rule of :mod:`envs.rules` again: (line, what)."""
    tree = ast.parse(source)
    found = []
    for node in ast.walk(tree):
        if _number(node) and node.value in STEP_LITERALS:  # type: ignore[attr-defined]
            found.append((node.lineno, f"literal {node.value!r} ({STEP_LITERALS[node.value]})"))  # type: ignore[attr-defined]
        if isinstance(node, ast.Tuple) and len(node.elts) == 2 and all(map(_number, node.elts)):
            pair = tuple(float(e.value) for e in node.elts)  # type: ignore[attr-defined]
            if pair in BANDS:
                found.append((node.lineno, f"{pair} ({BANDS[pair]})"))
        if _summer_months(node):
            found.append((node.lineno, "summer months (6..9)"))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            found.extend(_midpoints(node))
    return sorted(set(found))


def _scan() -> dict[str, list[tuple[int, str]]]:
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            copies = rule_copies(path.read_text())
            if copies:
                out[path.relative_to(ROOT).as_posix()] = copies
    return out


@pytest.mark.parametrize(
    "source",
    [
        "STEPS = 96\n",
        "n = x.reshape(35040, 5)\n",
        "dt = 900.0\n",
        "BAND = (23, 26)\n",
        "low, high = (20.0, 23.5)\n",
        "summer = (month >= 6) & (month <= 9)\n",
        "def f(heat, cool):\n    mid = 0.5 * (heat + cool)\n"
        "    return np.where(heat > cool, mid, heat)\n",
        "def f(h, c):\n    if c < h:\n        h = c = 0.5 * (c + h)\n",
    ],
)
def test_the_scan_finds_a_rule_written_again(source: str) -> None:
    assert rule_copies(source)


@pytest.mark.parametrize(
    "source",
    [
        "x = 0.5 * (lo + hi)\n",  # a bisection
        "def f(lo, hi):\n    s = 0.5 * (lo + hi)\n    return s if g(s) > 0 else lo\n",
        "r = 0.5 * (r_up + r_down)\n",
        "n = 97\n",
        "pair = (23.0, 26.5)\n",
    ],
)
def test_the_scan_leaves_other_code_alone(source: str) -> None:
    assert rule_copies(source) == []


def test_no_domain_rule_is_written_again_outside_envs_rules() -> None:
    found = {f: c for f, c in _scan().items() if f not in ALLOWED}
    lines = [f"{f}:{line}: {what}" for f, copies in found.items() for line, what in copies]
    assert not lines, "import the rule from envs.rules instead:\n" + "\n".join(lines)


def test_the_allow_list_has_no_stale_entries() -> None:
    found = _scan()
    stale = [f for f in ALLOWED if f not in found]
    assert not stale, f"{stale} no longer write a rule again: remove them from ALLOWED"
    assert found.get("envs/rules.py"), "envs.rules itself must hold the rules"


def test_rules_module_is_free_of_envs_imports() -> None:
    """envs.rules is imported by every layer; it must import nothing of the project."""
    tree = ast.parse(Path(rules.__file__).read_text())
    imported = [
        n.module if isinstance(n, ast.ImportFrom) else a.name
        for n in ast.walk(tree)
        if isinstance(n, ast.Import | ast.ImportFrom)
        for a in n.names
    ]
    assert not [m for m in imported if m and m.split(".")[0] in PACKAGES]
