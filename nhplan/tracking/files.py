"""Read what ``nhplan track`` and ``nhplan animate`` take: a path JSON or a track JSON.

A path JSON is what ``nhplan plan --out`` writes (``docs/result.schema.json``); a track JSON
is what ``nhplan track --out`` writes (``"kind": "track"``, the reference under
``"reference"`` and the driven states at the top level).  Bad content raises
:class:`~nhplan.errors.InputError` naming the file and the field.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan._input import read_bytes
from nhplan.errors import InputError
from nhplan.limits import Limits
from nhplan.trajectory import Trajectory
from nhplan.vehicles import Car, CarWithTrailers, vehicle
from nhplan.vehicles.presets import Vehicle, require_car

__all__ = ["TrackInput", "load_track_input"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TrackInput:
    """The content of a path or track JSON.

    Attributes
    ----------
    source
        The file.
    kind
        ``"path"`` or ``"track"``.
    path
        The reference path (``times`` set when the file has them).
    vehicle
        The car (or car with trailers) it was planned for.
    map
        The map file it names, resolved against the JSON's folder when not found as given,
        or ``None``.
    driven
        ``(M, 3)`` driven states (``(M, 3 + k)`` with ``k`` trailers) and ``(M,)`` times of a
        track, else ``None``.
    data
        The parsed JSON.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = pathlib.Path(tmp, "p.json")
    ...     doc = {"states": [[0, 0, 0], [1, 0, 0]], "vehicle": {"name": "car"}}
    ...     _ = p.write_text(json.dumps(doc))
    ...     got = load_track_input(p)
    >>> got.kind, len(got.path), got.vehicle.name, got.map
    ('path', 2, 'car', None)
    """

    source: str
    kind: str
    path: Trajectory
    vehicle: Vehicle
    map: str | None
    driven: tuple[FloatArray, FloatArray] | None
    data: dict[str, Any]


#: Exceptions numpy and float() raise on hostile numbers: nested, ragged, huge, not numbers.
_BAD_NUMBERS = (TypeError, ValueError, OverflowError, RecursionError)


def _numbers(value: Any, src: str, name: str) -> FloatArray:
    """``value`` as a float array of finite numbers within the coordinate limit."""
    try:
        arr = np.array(value, dtype=float)
    except _BAD_NUMBERS:
        raise InputError("must be lists of numbers", source=src, field=name) from None
    if not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", source=src, field=name)
    big = Limits().max_coordinate
    if arr.size and float(np.max(np.abs(arr))) > big:
        raise InputError(f"contains a number beyond {big:g} (limit max_coordinate)",
                         source=src, field=name)
    return arr


def _states(value: Any, src: str, name: str, width: int = 3) -> FloatArray:
    if not isinstance(value, list) or len(value) < 2:
        n = len(value) if isinstance(value, list) else 0
        raise InputError(f"needs a list of at least two [x, y, yaw] states, got {n}",
                         source=src, field=name)
    if not all(isinstance(row, list) for row in value):
        raise InputError("states must be [x, y, yaw, ...] lists", source=src, field=name)
    arr = _numbers(value, src, name)
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise InputError(f"states must be [x, y, yaw, ...] rows, got shape {arr.shape}",
                         source=src, field=name)
    if arr.shape[1] < width:
        raise InputError(f"states of a vehicle with {width - 3} trailer(s) need {width} "
                         f"columns, got {arr.shape[1]}", source=src, field=name)
    return arr[:, :width]


def _times(value: Any, n: int, src: str, name: str) -> FloatArray:
    """``n`` finite, non-decreasing times (s)."""
    if not isinstance(value, list):
        raise InputError(f"must be a list of {n} times", source=src, field=name)
    t = _numbers(value, src, name)
    if t.ndim != 1 or len(t) != n:
        raise InputError(f"{n} states need {n} times, got {len(value)}", source=src,
                         field=name)
    if np.any(np.diff(t) < 0):
        raise InputError("times must not decrease", source=src, field=name)
    return t


def _car_number(value: Any) -> float:
    """A car parameter: a number (not a boolean, a string or a list)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"expected a number, got {type(value).__name__}")
    return float(value)


def _articulated(value: dict[str, Any], src: str) -> CarWithTrailers:
    """The car with trailers a path JSON describes (``CarWithTrailers.to_dict``)."""
    tractor = value.get("tractor")
    if not isinstance(tractor, dict):
        raise InputError("a vehicle with trailers needs its tractor's parameters", source=src,
                         field="vehicle.tractor")
    car = {k: tractor[k] for k in ("name", "wheelbase", "length", "width", "rear_overhang",
                                   "max_steer") if k in tractor}
    spec = {"name": value.get("name", "custom-trailers"), "tractor": car,
            "hitch_offset": value.get("hitch_offset", 0.0), "trailers": value.get("trailers")}
    got = vehicle(spec, source=src)
    if not isinstance(got, CarWithTrailers):  # pragma: no cover - the spec names trailers
        raise InputError("not a vehicle with trailers", source=src, field="vehicle")
    return got


def _vehicle(value: Any, src: str) -> Vehicle:
    if value is None:
        return require_car(vehicle("car"))
    if not isinstance(value, dict):
        raise InputError("must be a mapping of car parameters", source=src, field="vehicle")
    if value.get("kind") == "car_with_trailers":
        return _articulated(value, src)
    keys = ("wheelbase", "length", "width", "rear_overhang")
    if all(k in value for k in keys):
        try:
            sizes = {k: _car_number(value[k]) for k in keys}
            name = str(value.get("name", "custom"))
            if value.get("max_steer") is not None:
                return Car(**sizes, max_steer=_car_number(value["max_steer"]), name=name)
            return Car(**sizes, min_turning_radius=_car_number(value.get("min_turning_radius",
                                                                         math.nan)), name=name)
        except (*_BAD_NUMBERS, InputError) as err:
            field = getattr(err, "field", None)
            raise InputError(f"bad car parameters: {getattr(err, 'message', err)}", source=src,
                             field=f"vehicle.{field}" if field else "vehicle") from None
    preset = value.get("name")
    if not isinstance(preset, str):
        raise InputError(f"no car parameters and no preset name (got {preset!r:.40})",
                         source=src, field="vehicle")
    try:
        found = vehicle(preset)
        return found if isinstance(found, CarWithTrailers) else require_car(found, source=src)
    except InputError:
        raise InputError(f"no car parameters and no known preset name ({preset!r})", source=src,
                         field="vehicle") from None


def load_track_input(path: str | Path) -> TrackInput:
    """Read a path JSON (``nhplan plan --out``) or a track JSON (``nhplan track --out``).

    Raises
    ------
    InputError
        A missing or unreadable file, not JSON, no ``states`` (or fewer than two), bad
        numbers, or a vehicle that cannot be rebuilt.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = pathlib.Path(tmp, "bad.json")
    ...     _ = p.write_text('{"status": "exact"}')
    ...     load_track_input(p)   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: .../bad.json: field 'states': needs a list of at least two ...
    """
    p = Path(path)
    src = str(path)
    raw = read_bytes(p, error=InputError)
    try:
        data = json.loads(raw.decode("utf-8-sig"))
    except RecursionError:
        raise InputError("not a JSON file (nested too deeply)", source=src) from None
    except ValueError as err:  # JSONDecodeError, UnicodeDecodeError, an over-long integer
        line = getattr(err, "lineno", None)
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError(f"not a JSON file ({first:.120})", source=src, line=line) from None
    if not isinstance(data, dict):
        raise InputError("expected a JSON object", source=src)
    kind = "track" if data.get("kind") == "track" else "path"
    ref = data.get("reference") if kind == "track" else data
    if not isinstance(ref, dict):
        raise InputError("missing the reference path", source=src, field="reference")
    prefix = "reference." if kind == "track" else ""
    veh = _vehicle(data.get("vehicle"), src)
    width = 3 + (veh.n_trailers if isinstance(veh, CarWithTrailers) else 0)
    states = _states(ref.get("states"), src, f"{prefix}states", width)
    traj = Trajectory.of(states)
    if len(traj) < 2:
        raise InputError("needs at least two distinct states", source=src,
                         field=f"{prefix}states")
    times = ref.get("times")
    if times is not None:
        t = _times(times, len(states), src, f"{prefix}times")
        if len(traj) == len(states):
            traj = Trajectory(traj.states, traj.gears, traj.length, t)
    driven = None
    if kind == "track":
        ds = _states(data.get("states"), src, "states", width)
        driven = (ds, _times(data.get("times"), len(ds), src, "times"))
    map_path = data.get("map")
    resolved: str | None = None
    if isinstance(map_path, str) and map_path:
        cand = Path(map_path)
        try:
            if "\x00" in map_path:
                raise ValueError("NUL byte")
            if not cand.exists() and not cand.is_absolute() and (p.parent / cand).exists():
                cand = p.parent / cand
        except (OSError, ValueError):  # a name too long or with a NUL byte: no such map
            raise InputError(f"not a usable file name: {map_path!r:.60}", source=src,
                             field="map") from None
        resolved = str(cand)
    return TrackInput(src, kind, traj, veh, resolved, driven, data)
