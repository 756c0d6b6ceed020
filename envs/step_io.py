"""What goes into and comes out of a step: the action check, the observation and the ``info``.

One implementation each, used by :class:`envs.simulator.BuildingSimulator`, the env
(:class:`envs.five_zone_env.FiveZoneEnv`) and the native vector env (:mod:`envs.vector`):

* :func:`as_array`, :func:`kernel_setpoints`, :func:`non_finite_error`: an action is refused
  with one ``ValueError`` before anything moves, or handed to the kernel as a C-contiguous
  float32/float64 array (numba never sees another type);
* :class:`ObservationBuilder`: the observation in the order of :mod:`envs.layout`, written by
  the compiled :func:`envs.kernel.observe` at offsets taken from the layout;
* :class:`StepInfo`: the ``info`` of :data:`envs.schema.STEP_INFO`.
"""

from __future__ import annotations

import reprlib
from collections.abc import Callable, Mapping

import numpy as np

from envs import kernel
from envs.layout import FORECAST_VARIABLES, N_ZONES, ObservationLayout
from envs.rules import SETPOINT_HIGH, SETPOINT_LOW
from envs.schema import RECORD, STEP_INFO, Schema, info_index

#: The action dtypes the kernel is compiled for.
KERNEL_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
#: The action shapes the simulator takes: per-zone setpoints, or one shared pair.
ACTION_SHAPES = ((2 * N_ZONES,), (2,))


def as_array(action: object) -> np.ndarray:
    """``action`` as a numpy array (no copy for an array), or a ``ValueError`` saying why not."""
    if type(action) is np.ndarray:
        return action
    try:
        return np.asarray(action)
    except (TypeError, ValueError):  # ragged lists and the like
        raise ValueError(
            f"action {reprlib.repr(action)} is not an array of numbers; pass a float32 array of "
            "°C setpoints"
        ) from None


def kernel_setpoints(a: np.ndarray, want: object) -> np.ndarray:
    """``a`` as the kernel takes it: a C-contiguous float32 or float64 array.

    Any real dtype is accepted: float32 and float64 pass unchanged (a copy only if not
    C-contiguous, aligned and writeable), float16, int and uint become float64 (exactly:
    setpoints are far from float64's integer limit), so numba always sees the same two array
    types. Anything else
    (bool, complex, object, str, datetime) is refused: no setpoint in °C is written that way.

    Args:
        a: the action(s), any shape (checked by the caller).
        want: the shape to name in the error, e.g. ``(10,)``.

    Raises:
        ValueError: ``a``'s dtype is not a real number type.
    """
    if a.dtype in KERNEL_DTYPES:
        # carray: C-contiguous, aligned and writeable (numba types read-only or unaligned
        # arrays apart and would compile the kernel again for them).
        return a if a.flags.carray else np.array(a, order="C")
    if a.dtype.kind not in "fiu":
        raise ValueError(
            f"action dtype {a.dtype} is not a real number type (float, int or uint); pass a "
            f"float32 array of shape {want} (°C setpoints)"
        )
    return np.ascontiguousarray(a, dtype=np.float64)


def non_finite_error(
    action: np.ndarray, what: str = "action", unchanged: str = "state unchanged"
) -> ValueError:
    """The error for an action with NaN or ±inf (nothing was changed)."""
    return ValueError(
        f"{what} contains NaN or infinity: {np.asarray(action).tolist()}; setpoints must be "
        f"finite °C in [{SETPOINT_LOW}, {SETPOINT_HIGH}] ({unchanged})"
    )


class ObservationBuilder:
    """The observations of one episode, in the order of an :class:`envs.layout.
    ObservationLayout`: the one builder of the env, the vector env and the simulator.

    The layout's exogenous fields come first (everything before ``zone_temperature``), then
    the five zone temperatures (the state), then the forecast of ``FORECAST_VARIABLES``; the
    compiled :func:`envs.kernel.observe` writes them at the offsets taken from the layout.

    Args:
        layout: the observation layout (its forecast length F).
        sources: per-step values ``(n_steps,)`` for each exogenous name of the layout and each
            forecast variable, over the episode's rows (the same rows as its
            :class:`EpisodeArrays`).

    Attributes:
        head: ``(n_steps, n_head)`` float32, the exogenous fields in layout order.
        forecast: ``(n_variables, n_steps)`` float32, the forecast variables.
        zone_at, forecast_at: where the zone temperatures and the forecast start in the
            observation.
    """

    def __init__(self, layout: ObservationLayout, sources: Mapping[str, np.ndarray]) -> None:
        zones, fc = layout.groups["zone_temperature"], layout.groups["forecast"]
        if zones.stop - zones.start != N_ZONES or fc.start != zones.stop or fc.stop != layout.dim:
            raise ValueError(
                "the observation layout must be: exogenous fields, the zone temperatures, the "
                f"forecast (got zone_temperature at {zones}, forecast at {fc})"
            )
        head = layout.names[: zones.start]
        missing = [n for n in dict.fromkeys((*head, *FORECAST_VARIABLES)) if n not in sources]
        if missing:
            raise ValueError(f"observation sources missing for {missing}")
        self.layout = layout
        self.head = np.ascontiguousarray(np.column_stack([sources[n] for n in head]), np.float32)
        self.forecast = np.ascontiguousarray(
            np.stack([sources[v] for v in FORECAST_VARIABLES]), np.float32
        )
        self.zone_at, self.forecast_at = zones.start, fc.start
        self.n_steps = self.head.shape[0]

    def observe(self, x: np.ndarray, i: int) -> np.ndarray:
        """The observation ``(obs_dim,)`` float32 at row ``i`` with node temperatures ``x``."""
        if not 0 <= i < self.n_steps - self.layout.forecast_steps:
            raise IndexError(f"row {i} has no full forecast in these {self.n_steps} rows")
        obs = np.empty(self.layout.dim, dtype=np.float32)
        kernel.observe(x, i, self.head, self.forecast, self.zone_at, self.forecast_at, obs)
        return obs


def _info_function(entries: tuple[tuple[str, Schema | None, str, int | None], ...]) -> Callable:
    """``f(rec, ep, <the env's values>) -> dict`` of :data:`envs.schema.STEP_INFO`, written out
    as one dict display from the declaration: it runs on every step, and a literal dict is the
    cheapest to build."""
    params, items = ["rec", "ep"], []
    for key, schema, field, item in entries:
        if schema is None:
            params.append(field)
            items.append(f"{key!r}: {field}")
            continue
        idx = info_index(schema, field, item)
        name = "rec" if schema is RECORD else "ep"
        at = f"{idx.start}:{idx.stop}" if isinstance(idx, slice) else str(idx)
        items.append(f"{key!r}: {name}[{at}]")
    source = f"lambda {', '.join(params)}: {{{', '.join(items)}}}"
    return eval(source)  # noqa: S307 (text built above from the declaration)


class StepInfo:
    """The ``info`` of a step (:data:`envs.schema.STEP_INFO`): the one builder of the env's and
    the vector env's infos.

    ``row(rec, ep, timestamp, step, occupied, clipped, clipped_total, conflicts)``: one env's,
    from its record row ``(N_REC,)`` and episode row ``(EP_COLS,)``; the values are views of
    the record row and numpy scalars. ``batch(recs)``: the vector env's record fields,
    ``(n_envs,)`` or ``(n_envs, 5)`` per key, from the records ``(n_envs, N_REC)``.
    """

    row: Callable[..., dict]

    def __init__(self) -> None:
        self.row = _info_function(STEP_INFO)
        self._batch = tuple(
            ((slice(None), info_index(schema, field, item)), key)
            for key, schema, field, item in STEP_INFO
            if schema is RECORD
        )

    def batch(self, recs: np.ndarray) -> dict[str, np.ndarray]:
        return {key: recs[idx] for idx, key in self._batch}


STEP_INFO_BUILDER = StepInfo()
