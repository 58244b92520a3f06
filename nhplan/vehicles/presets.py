"""Named vehicles and construction of a :class:`Car` from a name, a mapping or a YAML file."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from nhplan.errors import InputError
from nhplan.vehicles.car import Car

__all__ = ["PRESETS", "load_vehicle", "vehicle"]

#: Preset vehicles by name.
PRESETS: dict[str, Car] = {
    # A mid-size passenger car.
    "car": Car(
        name="car", wheelbase=2.7, length=4.5, width=1.8, rear_overhang=0.85, max_steer=0.6
    ),
    # The TPCAP parking competition vehicle: wheelbase 2.8 m, front overhang 0.96 m,
    # rear overhang 0.929 m, width 1.942 m; nhplan takes max steer 0.75 rad (r_min 3.0056 m).
    "tpcap": Car(
        name="tpcap",
        wheelbase=2.8,
        length=2.8 + 0.96 + 0.929,
        width=1.942,
        rear_overhang=0.929,
        max_steer=0.75,
    ),
    # A small Ackermann robot car (about F1TENTH-sized, in metres).
    "robot": Car(
        name="robot", wheelbase=0.33, length=0.55, width=0.3, rear_overhang=0.1, max_steer=0.4
    ),
}

_FIELDS = ("wheelbase", "length", "width", "rear_overhang", "max_steer", "min_turning_radius")


def vehicle(spec: str | Mapping[str, Any] | Car, *, source: str | None = None) -> Car:
    """Return a :class:`Car` from a preset name, a mapping of parameters, or a ``Car``.

    A mapping may name a ``preset`` and override some of its fields, or give all fields.
    ``max_steer_deg`` is accepted in place of ``max_steer``.

    Examples
    --------
    >>> vehicle("tpcap").min_turning_radius
    3.005...
    >>> vehicle({"preset": "car", "width": 2.0}).footprint
    Rectangle(xmin=-0.85, ymin=-1.0, xmax=3.65, ymax=1.0)
    >>> vehicle("bus")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'vehicle': unknown vehicle preset 'bus'
    (known: car, robot, tpcap)

    Raises
    ------
    InputError
        Unknown preset, unknown field, or invalid parameter value.
    """
    if isinstance(spec, Car):
        return spec
    if isinstance(spec, str):
        try:
            return PRESETS[spec]
        except KeyError:
            known = ", ".join(sorted(PRESETS))
            raise InputError(
                f"unknown vehicle preset '{spec}' (known: {known})", source=source, field="vehicle"
            ) from None
    if not isinstance(spec, Mapping):
        raise InputError(
            f"must be a preset name or a mapping, got {type(spec).__name__}",
            source=source,
            field="vehicle",
        )
    params: dict[str, Any] = dict(spec)
    base: dict[str, Any] = {}
    if "preset" in params:
        preset = vehicle(str(params.pop("preset")), source=source)
        base = {k: getattr(preset, k) for k in ("wheelbase", "length", "width", "rear_overhang")}
        base["name"] = preset.name
        if "max_steer" not in params and "min_turning_radius" not in params and (
            "max_steer_deg" not in params
        ):
            base["max_steer"] = preset.max_steer
    if "max_steer_deg" in params:
        deg = params.pop("max_steer_deg")
        try:
            params["max_steer"] = math.radians(float(deg))
        except (TypeError, ValueError):
            raise InputError(
                f"must be a number, got {deg!r}", source=source, field="vehicle.max_steer_deg"
            ) from None
    allowed = {*_FIELDS, "name", "max_speed"}
    unknown = sorted(set(params) - allowed)
    if unknown:
        raise InputError(
            f"unknown vehicle field(s) {', '.join(unknown)} (known: {', '.join(sorted(allowed))})",
            source=source,
            field="vehicle",
        )
    merged = {**base, **params}
    missing = [k for k in ("wheelbase", "length", "width", "rear_overhang") if k not in merged]
    if missing:
        raise InputError(
            f"missing vehicle field(s) {', '.join(missing)}", source=source, field="vehicle"
        )
    merged.setdefault("name", "custom")
    try:
        return Car(**merged)
    except InputError as err:
        field = f"vehicle.{err.field}" if err.field else "vehicle"
        raise InputError(err.message, source=source, field=field) from None


def load_vehicle(spec: str | Path) -> Car:
    """A vehicle from a preset name or a YAML file holding the :class:`Car` fields.

    The file holds the fields at its top level or under a single ``vehicle`` key.

    Examples
    --------
    >>> load_vehicle("robot").wheelbase
    0.33
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp, "van.yaml")
    ...     _ = path.write_text("vehicle: {preset: car, length: 5.2, max_steer_deg: 30}")
    ...     van = load_vehicle(path)
    >>> van.name, van.length, round(van.min_turning_radius, 3)
    ('car', 5.2, 4.677)
    """
    text_spec = str(spec)
    if text_spec in PRESETS:
        return PRESETS[text_spec]
    path = Path(text_spec)
    if path.suffix.lower() not in (".yaml", ".yml") and not path.exists():
        return vehicle(text_spec)  # raises the 'unknown preset' error
    if not path.is_file():
        raise InputError("file not found", source=text_spec)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a text file", source=text_spec) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(err, "problem", None) or "invalid YAML"
        raise InputError(f"YAML syntax error: {problem}", source=text_spec, line=line) from None
    if isinstance(data, Mapping) and "vehicle" in data and len(data) == 1:
        data = data["vehicle"]
    if data is None:
        raise InputError("file is empty", source=text_spec)
    return vehicle(data, source=text_spec)
