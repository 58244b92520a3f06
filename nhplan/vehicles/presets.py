"""Named vehicles and construction of a :class:`Car` from a name, a mapping or a YAML file."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from nhplan._input import FieldPath, YamlDoc, check_number, describe, read_yaml
from nhplan.errors import InputError
from nhplan.limits import Limits, resolve
from nhplan.vehicles.car import Car
from nhplan.vehicles.trailer_spec import articulated, is_articulated, number_paths, parse_field
from nhplan.vehicles.trailers import CarWithTrailers, Trailer

__all__ = [
    "KEYS",
    "NUMBER_KEYS",
    "PRESETS",
    "TRAILER_PRESETS",
    "Vehicle",
    "check_vehicle_numbers",
    "load_vehicle",
    "require_car",
    "vehicle",
]

#: Any vehicle nhplan can build from a name or a file.
Vehicle = Car | CarWithTrailers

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

#: Articulated preset vehicles (a tractor pulling trailers) by name.
TRAILER_PRESETS: dict[str, CarWithTrailers] = {
    # The "car" preset with a 2.5 m x 1.6 m box trailer on a ball 0.15 m behind its bumper;
    # the box starts 1.0 m behind the ball (the drawbar), its axle under the box's middle.
    "car-trailer": CarWithTrailers(
        name="car-trailer",
        tractor=PRESETS["car"],
        hitch_offset=-1.0,
        trailers=(
            Trailer(length=2.25, width=1.6, front=1.25, rear=1.25,
                    max_hitch_angle=math.radians(60)),
        ),
    ),
    # A tractor (wheelbase 3.5 m, width 3.0 m, 4.5 m from the rear axle to the front, 1.0 m to the
    # back, max steer 0.6 rad) with a semi-trailer on a fifth wheel over its rear axle; the
    # trailer, 3.0 m wide, reaches from 1.0 m ahead of the kingpin to 9.0 m behind it, its axle
    # 8.0 m behind the kingpin.
    "truck-trailer": CarWithTrailers(
        name="truck-trailer",
        tractor=Car(name="truck", wheelbase=3.5, length=5.5, width=3.0, rear_overhang=1.0,
                    max_steer=0.6),
        hitch_offset=0.0,
        trailers=(
            Trailer(length=8.0, width=3.0, front=9.0, rear=1.0,
                    max_hitch_angle=math.radians(60)),
        ),
    ),
    # An airport baggage tug (3.0 m x 1.4 m) pulling two 2.6 m x 1.4 m carts on drawbars: each
    # hitch 0.3 m behind the towing body's rear, each cart's axle under its middle, its box
    # starting 1.0 m behind the hitch.
    "tug-2": CarWithTrailers(
        name="tug-2",
        tractor=Car(name="tug", wheelbase=1.8, length=3.0, width=1.4, rear_overhang=0.5,
                    max_steer=0.6),
        hitch_offset=-0.8,
        trailers=tuple(
            Trailer(length=2.3, width=1.4, front=1.3, rear=1.3, hitch_offset=-1.6,
                    max_hitch_angle=math.radians(60))
            for _ in range(2)
        ),
    ),
}

_FIELDS = ("wheelbase", "length", "width", "rear_overhang", "max_steer", "min_turning_radius")
#: The keys of a vehicle mapping that hold numbers.
NUMBER_KEYS = (*_FIELDS, "max_steer_deg", "max_speed")
#: Every key a vehicle mapping accepts.
KEYS = ("preset", "name", *_FIELDS, "max_steer_deg", "max_speed")


def vehicle(spec: str | Mapping[str, Any] | Vehicle, *, source: str | None = None) -> Vehicle:
    """Return a :class:`Car` from a preset name, a mapping of parameters, or a ``Car``.

    A mapping may name a ``preset`` and override some of its fields, or give all fields.
    ``max_steer_deg`` is accepted in place of ``max_steer``.

    >>> vehicle("tpcap").min_turning_radius
    3.005...

    Raises
    ------
    InputError
        Unknown preset, unknown field, or invalid parameter value.
    """
    if isinstance(spec, (Car, CarWithTrailers)):
        return spec
    if isinstance(spec, str):
        key = spec.strip().lower().replace("_", "-")
        found: Vehicle | None = (
            PRESETS.get(spec) or PRESETS.get(key) or TRAILER_PRESETS.get(spec)
            or TRAILER_PRESETS.get(key)
        )
        if found is not None:
            return found
        every = {**PRESETS, **TRAILER_PRESETS}
        known = ", ".join(sorted(every))
        raise InputError(
            f"unknown vehicle preset '{spec}'{_did_you_mean(spec, every)} (known: {known})",
            source=source,
            field="vehicle",
        )
    if not isinstance(spec, Mapping):
        raise InputError(
            f"must be a preset name or a mapping, got {type(spec).__name__}",
            source=source,
            field="vehicle",
        )
    params: dict[str, Any] = dict(spec)
    if is_articulated(params, TRAILER_PRESETS):
        return articulated(
            params, source=source, preset_lookup=TRAILER_PRESETS.get,
            car_of=lambda s: require_car(vehicle(s, source=source), source=source,
                                         field="vehicle.tractor"),
        )
    unknown = sorted(str(k) for k in params if k not in KEYS)
    if unknown:
        raise InputError(
            f"unknown vehicle field(s) {', '.join(unknown)} (known: {', '.join(KEYS)})",
            source=source,
            field=f"vehicle.{unknown[0]}",
        )
    for key in NUMBER_KEYS:
        if key in params:
            params[key] = check_number(
                params[key], lambda m, k=key: _fail(m, f"vehicle.{k}", source)
            )
    if "name" in params and (
        not isinstance(params["name"], (str, int, float)) or isinstance(params["name"], bool)
    ):
        _fail(f"must be text, got {describe(params['name'])}", "vehicle.name", source)
    base: dict[str, Any] = {}
    if "preset" in params:
        preset_name = params.pop("preset")
        if not isinstance(preset_name, str):
            _fail(f"must be a preset name, got {describe(preset_name)}", "vehicle.preset", source)
        preset = vehicle(preset_name, source=source)
        base = {k: getattr(preset, k) for k in ("wheelbase", "length", "width", "rear_overhang")}
        overrides = [k for k in params if k not in ("name", "max_speed")]
        # A preset with changed dimensions is no longer that preset: say so in its name.
        base["name"] = f"{preset.name} (modified)" if overrides else preset.name
        if "max_steer" not in params and "min_turning_radius" not in params and (
            "max_steer_deg" not in params
        ):
            base["max_steer"] = preset.max_steer
    if "max_steer_deg" in params:
        if "max_steer" in params:
            _fail("give max_steer or max_steer_deg, not both", "vehicle.max_steer_deg", source)
        params["max_steer"] = math.radians(params.pop("max_steer_deg"))
    if "name" in params:
        params["name"] = str(params["name"])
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
    except (OverflowError, ValueError, ArithmeticError) as err:  # e.g. huge sizes multiplied
        raise InputError(f"invalid vehicle: {err}", source=source, field="vehicle") from None


def require_car(value: Vehicle, *, source: str | None = None, field: str = "vehicle") -> Car:
    """``value`` itself if it is a :class:`Car`; an :class:`InputError` for articulated vehicles.

    For the parts of nhplan that handle cars only (tracking, for one).

    Examples
    --------
    >>> require_car(vehicle("car")).name
    'car'
    >>> require_car(vehicle("truck-trailer"), field="vehicle")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'vehicle': 'truck-trailer' pulls trailers; only cars ...
    """
    if isinstance(value, Car):
        return value
    raise InputError(
        f"'{value.name}' pulls trailers; only cars are supported here", source=source, field=field
    )


def _did_you_mean(name: str, known: Mapping[str, Any]) -> str:
    """``"; did you mean 'car'?"`` for the closest known name, or ``""``.

    Examples
    --------
    >>> _did_you_mean("cr", PRESETS)
    "; did you mean 'car'?"
    >>> _did_you_mean("zzzzzz", PRESETS)
    ''
    """
    import difflib

    match = difflib.get_close_matches(name.lower(), list(known), n=1, cutoff=0.5)
    return f"; did you mean '{match[0]}'?" if match else ""


def _fail(message: str, field: str, source: str | None) -> Any:
    raise InputError(message, source=source, field=field)


def load_vehicle(spec: str | Path, *, limits: Limits | None = None) -> Vehicle:
    """A vehicle from a preset name or a YAML file holding the :class:`Car` fields.

    The file is a mapping of the keys in :data:`KEYS` (``preset``, ``name``, ``wheelbase``,
    ``length``, ``width``, ``rear_overhang``, ``max_steer`` or ``max_steer_deg`` or
    ``min_turning_radius``, ``max_speed``), optionally under one top-level ``vehicle:`` key.

    A file without a ``name`` that changes a preset (or gives all fields) names the vehicle
    after the file.

    Raises
    ------
    InputError
        Unknown preset, or a missing or invalid file; the message names the file, the field
        and its line.

    Examples
    --------
    A preset name gives the preset itself:

    >>> load_vehicle("robot") is PRESETS["robot"]
    True

    A file may start from a preset and change some of its fields:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp, "van.yaml")
    ...     _ = path.write_text("vehicle:\\n  preset: car\\n  name: van\\n  length: 5.2\\n"
    ...                         "  max_steer_deg: 30\\n")
    ...     van = load_vehicle(path)
    >>> van.name, van.length, van.wheelbase, round(van.max_steer, 4)
    ('van', 5.2, 2.7, 0.5236)

    A bad value is reported with the file, line and field:

    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp, "van.yaml")
    ...     _ = path.write_text("preset: car\\nwidth: -1.9\\n")
    ...     load_vehicle(path)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: .../van.yaml:2: field 'width': must be > 0, got -1.9

    >>> import pathlib, tempfile
    >>> load_vehicle("Car").name
    'car'
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp, "wide_car.yaml")
    ...     _ = path.write_text("preset: car\\nwidth: 2.1\\n")
    ...     car = load_vehicle(path)
    >>> car.name, car.width, car.length
    ('wide_car', 2.1, 4.5)
    """
    text_spec = str(spec)
    if text_spec in PRESETS or text_spec.lower() in PRESETS:
        return PRESETS[text_spec.lower()]
    path = Path(text_spec)
    try:
        exists = path.exists()
    except (OSError, ValueError):
        exists = False
    if path.suffix.lower() not in (".yaml", ".yml") and not exists:
        return vehicle(text_spec)  # raises the 'unknown preset' error
    doc = read_yaml(path, limits=resolve(limits), error=InputError)
    data = doc.data
    prefix: FieldPath = ()
    if isinstance(data, Mapping) and "vehicle" in data and len(data) == 1:
        data = data["vehicle"]
        prefix = ("vehicle",)
    if not isinstance(data, Mapping):
        doc.fail(f"a vehicle file must be a mapping of Car fields (or a car with trailers), "
                 f"got {describe(data)}", prefix)
    car = _vehicle_from_doc(doc, data, prefix)
    if "name" not in data and set(data) != {"preset"}:
        # The file's own vehicle (a preset with overrides, or all fields): named after the file.
        car = dataclasses.replace(car, name=path.stem)
    return car


def check_vehicle_numbers(doc: YamlDoc, data: Mapping[str, Any], prefix: FieldPath) -> None:
    """Check the type and magnitude of every numeric vehicle field, with its line.

    Examples
    --------
    >>> from nhplan._input import read_yaml
    >>> doc = read_yaml(Path("v.yaml"), "trailers:\\n  - {length: yes}\\n", error=InputError)
    >>> check_vehicle_numbers(doc, doc.data, ())
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: v.yaml:2: field 'trailers[0].length': must be a number, got ...True
    """
    for key in NUMBER_KEYS:  # type and magnitude, with the line of the field
        if key in data:
            doc.number((*prefix, key))
    if isinstance(data, Mapping) and is_articulated(data, TRAILER_PRESETS):
        for path in number_paths(data):
            doc.number((*prefix, *path))
        tractor = data.get("tractor")
        if isinstance(tractor, Mapping):
            for key in NUMBER_KEYS:
                if key in tractor:
                    doc.number((*prefix, "tractor", key))


def _vehicle_from_doc(doc: YamlDoc, data: Mapping[str, Any], prefix: FieldPath) -> Vehicle:
    check_vehicle_numbers(doc, data, prefix)
    try:
        return vehicle(data, source=doc.source)
    except InputError as err:
        path: FieldPath = prefix
        if err.field and err.field.startswith("vehicle."):
            path = (*prefix, *parse_field(err.field.split(".", 1)[1]))
        doc.fail(err.message, path)
