"""The world's data layouts: offsets generated from one declaration, arrays filled and read by
name, and one observation / info builder that agrees with ``envs.layout``."""

from __future__ import annotations

import numpy as np
import pytest

from envs import dx_coil, kernel, schema
from envs.five_zone_env import FiveZoneEnv
from envs.layout import FORECAST_VARIABLES, observation_layout
from envs.schema import CONSTANTS, DX, EPISODE, RECORD, STEP_INFO, Schema
from envs.step_io import STEP_INFO_BUILDER, ObservationBuilder

SCHEMAS = {"REC": RECORD, "EP": EPISODE, "C": CONSTANTS, "D": DX}
MODULE = {"REC": kernel, "EP": kernel, "C": kernel, "D": dx_coil}


@pytest.mark.parametrize("prefix", SCHEMAS)
def test_offsets_are_contiguous_and_follow_the_declaration(prefix):
    s = SCHEMAS[prefix]
    at = 0
    for name, size in s.fields:
        assert s.offset(name) == at and s.size(name) == size
        assert s.span(name) == slice(at, at + size)
        at += size
    assert s.width == at == sum(size for _, size in s.fields)


@pytest.mark.parametrize("prefix", SCHEMAS)
def test_the_kernels_offsets_are_the_declarations(prefix):
    """Each field has its ``<PREFIX>_<NAME>`` int in the compiled module, equal to its offset,
    and the module has no other ``<PREFIX>_`` offsets (none written by hand)."""
    s, module = SCHEMAS[prefix], MODULE[prefix]
    want = {f"{prefix}_{name.upper()}": s.offset(name) for name in s.names}
    have = {
        k: v
        for k, v in vars(module).items()
        if k.startswith(prefix + "_") and isinstance(v, int) and k != "EP_COLS"
    }
    assert have == want
    assert (kernel.N_REC, kernel.EP_COLS, kernel.CONST_COLS, dx_coil.DX_COLS) == (
        RECORD.width,
        EPISODE.width,
        CONSTANTS.width,
        DX.width,
    )
    assert CONSTANTS.size("dx") == DX.width


def test_offsets_move_with_the_declaration():
    a = Schema("a", (("x", 1), ("y", 3), ("z", 2)))
    b = Schema("b", (("y", 3), ("x", 1), ("z", 2)))
    assert (a.offset("x"), a.offset("y"), a.offset("z")) == (0, 1, 4)
    assert (b.offset("x"), b.offset("y"), b.offset("z")) == (3, 0, 4)


def test_declarations_are_checked():
    with pytest.raises(ValueError, match="repeat"):
        Schema("s", (("x", 1), ("x", 2)))
    with pytest.raises(ValueError, match="sizes"):
        Schema("s", (("x", 0),))
    with pytest.raises(KeyError, match="no field 'nope'"):
        RECORD.offset("nope")


def test_the_compiled_modules_know_the_declarations_they_were_written_against():
    assert kernel.SCHEMA_DIGEST == dx_coil.SCHEMA_DIGEST == schema.DIGEST
    schema.check_compiled_against("envs.kernel", schema.DIGEST)
    with pytest.raises(ImportError, match="SCHEMA_DIGEST = "):
        schema.check_compiled_against("envs.kernel", "0" * 16)


SMALL = Schema("small table", (("a", 1), ("b", 2)))


def test_filling_rows_by_name():
    t = SMALL.pack_rows({"b": np.array([[1.0, 2.0], [3.0, 4.0]]), "a": [5.0, 6.0]}, 2)
    np.testing.assert_array_equal(t, [[5.0, 1.0, 2.0], [6.0, 3.0, 4.0]])
    assert t.flags.c_contiguous and t.dtype == np.float64
    t = SMALL.pack_rows({"a": 7.0, "b": np.zeros((2, 2))}, 2)  # a scalar fills a size-1 column
    np.testing.assert_array_equal(SMALL.get(t, "a"), [7.0, 7.0])


@pytest.mark.parametrize(
    ("columns", "message"),
    [
        ({"a": [1.0, 2.0]}, r"small table: missing fields \['b'\]"),
        ({"a": [1.0, 2.0], "b": np.zeros((2, 2)), "c": 1.0}, r"unknown fields \['c'\]"),
        ({"a": [1.0, 2.0], "b": np.zeros((2, 3))}, r"field 'b' must have shape \(2, 2\)"),
        ({"a": [1.0, 2.0, 3.0], "b": np.zeros((2, 2))}, r"field 'a' must have shape \(2, 1\)"),
        ({"a": [1.0, 2.0], "b": 1.0}, r"field 'b' must have shape \(2, 2\), got shape \(\)"),
    ],
)
def test_filling_rows_rejects_missing_extra_and_wrong_width_fields(columns, message):
    with pytest.raises(ValueError, match=message):
        SMALL.pack_rows(columns, 2)


def test_filling_a_vector_by_name():
    np.testing.assert_array_equal(SMALL.pack({"a": 1.0, "b": [2.0, 3.0]}), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"missing fields \['a'\]"):
        SMALL.pack({"b": [2.0, 3.0]})
    with pytest.raises(ValueError, match=r"unknown fields \['q'\]"):
        SMALL.pack({"a": 1.0, "b": [2.0, 3.0], "q": 0.0})
    with pytest.raises(ValueError, match=r"field 'b' takes 2 value\(s\), got shape \(3,\)"):
        SMALL.pack({"a": 1.0, "b": [2.0, 3.0, 4.0]})


def test_reading_by_name_gives_views():
    t = SMALL.zeros(4)
    SMALL.get(t, "b")[:] = 2.0
    SMALL.get(t, "a")[1] = 9.0
    assert SMALL.get(t, "b").shape == (4, 2) and SMALL.get(t, "a").shape == (4,)
    np.testing.assert_array_equal(t[1], [9.0, 2.0, 2.0])
    assert SMALL.get(t[1], "a") == 9.0
    with pytest.raises(ValueError, match="last dimension 3"):
        SMALL.get(np.zeros((4, 5)), "a")


@pytest.fixture(scope="module")
def env() -> FiveZoneEnv:
    e = FiveZoneEnv("Pittsburgh", period=("01-09", 1))
    e.reset(seed=0)
    return e


def test_the_plant_and_episode_arrays_are_filled_by_name(env):
    plant, table = env.plant, env._arrays.table
    assert plant.consts.shape == (CONSTANTS.width,) and table.shape[1] == EPISODE.width
    np.testing.assert_array_equal(CONSTANTS.get(plant.consts, "cap_h"), plant.cap_heating)
    np.testing.assert_array_equal(CONSTANTS.get(plant.consts, "area"), plant.area_frac)
    np.testing.assert_array_equal(EPISODE.get(table, "t_out"), env._arrays.t_out)
    assert set(np.unique(EPISODE.get(table, "energy_weight"))) == {0.1, 1.0}
    assert (EPISODE.get(table, "lambda_e") == 1e-4).all()
    dx = CONSTANTS.get(plant.consts, "dx")
    assert DX.get(dx, "rho") == pytest.approx(1.2, rel=0.05)


@pytest.mark.parametrize("f", [0, 1, 4, 20])
def test_the_observation_builder_follows_the_layout(f):
    """Every element lands where ``envs.layout`` names it, for several forecast lengths."""
    layout = observation_layout(f)
    n = 30
    head = layout.names[: layout.groups["zone_temperature"].start]
    # Distinct values per source and row: source j at row i holds 1000 j + i.
    sources = {name: 1000.0 * j + np.arange(n) for j, name in enumerate(head)}
    for name in FORECAST_VARIABLES:
        sources.setdefault(name, -1.0 - np.arange(n))
    builder = ObservationBuilder(layout, sources)
    x = 40.0 + np.arange(12.0)
    i = 3
    obs = builder.observe(x, i)
    assert obs.shape == (layout.dim,) and obs.dtype == np.float32
    for name in head:
        assert layout.get(obs, name) == sources[name][i], name
    np.testing.assert_array_equal(layout.get(obs, "zone_temperature"), x[:5])
    assert layout.groups["forecast"].stop == layout.dim
    for var in FORECAST_VARIABLES:
        got = layout.get(obs, f"forecast_{var}")
        np.testing.assert_array_equal(got, sources[var][i + 1 : i + 1 + f], err_msg=var)
    with pytest.raises(IndexError, match="no full forecast"):
        builder.observe(x, n - f)


def test_the_observation_builder_names_missing_sources():
    with pytest.raises(ValueError, match=r"missing for \['wind_speed'\]"):
        layout = observation_layout(2)
        head = layout.names[: layout.groups["zone_temperature"].start]
        ObservationBuilder(layout, {n: np.zeros(5) for n in head if n != "wind_speed"})


def test_the_info_builder_reads_the_declared_fields(env):
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.full(10, 21.0, np.float32))
    rec, ep = env._records[0], env._arrays.table[env.warmup_steps]
    assert list(info) == [key for key, *_ in STEP_INFO]  # the declared order
    for key, s, field, item in STEP_INFO:
        if s is None:  # the env's own values
            continue
        src = rec if s is RECORD else ep
        want = s.get(src, field) if item is None else s.get(src, field)[item]
        np.testing.assert_array_equal(info[key], want, err_msg=key)
    assert info["step"] == 0 and info["clipped_actions"] == 0
    assert info["setpoint_conflicts"] == int(RECORD.get(rec, "conflicts"))
    batch = STEP_INFO_BUILDER.batch(np.stack([rec, 2 * rec]))
    assert sorted(batch) == sorted(k for k, s, _, _ in STEP_INFO if s is RECORD)
    np.testing.assert_array_equal(batch["power_w"], [info["power_w"], 2 * info["power_w"]])
    assert batch["zone_temperature"].shape == (2, 5)
