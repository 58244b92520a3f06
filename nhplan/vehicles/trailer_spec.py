"""A :class:`CarWithTrailers` from a mapping (a vehicle YAML file, a world's ``vehicle:``).

The mapping (optionally starting from a trailer preset, whose fields it overrides)::

    preset: truck-trailer        # optional
    name: my-rig
    tractor: car                 # a car preset name, or a mapping of car fields
    hitch_offset: 0.0            # trailer 1's hitch on the tractor (m, negative = behind)
    trailers:                    # 1 to 3, first the one on the tractor
      - {length: 8.0, width: 3.0, front: 9.0, rear: 1.0, max_hitch_angle_deg: 60}

Each trailer takes ``length``, ``width``, ``front``, ``rear``, ``hitch_offset`` (default 0) and
``max_hitch_angle`` (rad) or ``max_hitch_angle_deg``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from typing import Any, NoReturn

from nhplan._input import FieldPath, check_number, describe
from nhplan.errors import InputError
from nhplan.vehicles.car import Car
from nhplan.vehicles.trailers import MAX_TRAILERS, CarWithTrailers, Trailer

__all__ = ["ARTICULATED_KEYS", "TRAILER_KEYS", "articulated", "is_articulated", "number_paths",
           "parse_field"]

#: Keys of an articulated vehicle mapping.
ARTICULATED_KEYS = ("preset", "name", "tractor", "hitch_offset", "trailers")
#: Keys of one trailer's mapping.
TRAILER_KEYS = ("length", "width", "front", "rear", "hitch_offset", "max_hitch_angle",
                "max_hitch_angle_deg")


def is_articulated(params: Mapping[str, Any], trailer_presets: Mapping[str, Any]) -> bool:
    """Whether a vehicle mapping describes a car with trailers.

    Examples
    --------
    >>> is_articulated({"preset": "truck-trailer"}, {"truck-trailer": None})
    True
    >>> is_articulated({"preset": "car", "width": 2.0}, {"truck-trailer": None})
    False
    """
    preset = params.get("preset")
    return "trailers" in params or "tractor" in params or (
        isinstance(preset, str) and preset.strip().lower().replace("_", "-") in trailer_presets
    )


def number_paths(data: Mapping[str, Any]) -> list[FieldPath]:
    """Paths of the numeric fields in an articulated mapping (to check them with their lines).

    Examples
    --------
    >>> number_paths({"hitch_offset": 0, "trailers": [{"length": 2, "front": 1}]})
    [('hitch_offset',), ('trailers', 0, 'length'), ('trailers', 0, 'front')]
    """
    out: list[FieldPath] = []
    if "hitch_offset" in data:
        out.append(("hitch_offset",))
    trailers = data.get("trailers")
    if isinstance(trailers, list):
        for i, t in enumerate(trailers):
            if isinstance(t, Mapping):
                out += [("trailers", i, key) for key in t if key in TRAILER_KEYS]
    return out


def parse_field(field: str) -> FieldPath:
    """The path of a field name such as ``"trailers[1].length"``.

    Examples
    --------
    >>> parse_field("trailers[1].length")
    ('trailers', 1, 'length')
    """
    out: list[str | int] = []
    for name, index in re.findall(r"([^.\[\]]+)|\[(\d+)\]", field):
        out.append(int(index) if index else name)
    return tuple(out)


def _fail(message: str, field: str, source: str | None) -> NoReturn:
    raise InputError(message, source=source, field=f"vehicle.{field}")


def _trailer(spec: Any, i: int, source: str | None) -> Trailer:
    where = f"trailers[{i}]"
    if isinstance(spec, Trailer):
        return spec
    if not isinstance(spec, Mapping):
        _fail(f"must be a mapping of trailer fields, got {describe(spec)}", where, source)
    unknown = sorted(str(k) for k in spec if k not in TRAILER_KEYS)
    if unknown:
        _fail(f"unknown trailer field(s) {', '.join(unknown)} (known: {', '.join(TRAILER_KEYS)})",
              f"{where}.{unknown[0]}", source)
    values: dict[str, float] = {}
    for key in TRAILER_KEYS:
        if key in spec:
            values[key] = check_number(
                spec[key], lambda m, k=key: _fail(m, f"{where}.{k}", source))
    if "max_hitch_angle_deg" in values:
        if "max_hitch_angle" in values:
            _fail("give max_hitch_angle or max_hitch_angle_deg, not both",
                  f"{where}.max_hitch_angle_deg", source)
        values["max_hitch_angle"] = math.radians(values.pop("max_hitch_angle_deg"))
    missing = [k for k in ("length", "width", "front", "rear", "max_hitch_angle")
               if k not in values]
    if missing:
        _fail(f"missing trailer field(s) {', '.join(missing)}", where, source)
    try:
        return Trailer(**values)
    except InputError as err:
        raise InputError(err.message, source=source,
                         field=f"vehicle.{where}.{err.field}") from None


def articulated(
    params: Mapping[str, Any],
    *,
    source: str | None,
    preset_lookup: Callable[[str], CarWithTrailers | None],
    car_of: Callable[[Any], Car],
) -> CarWithTrailers:
    """Build a :class:`CarWithTrailers` from ``params`` (the module docstring's mapping).

    ``preset_lookup`` finds a trailer preset by name; ``car_of`` builds the tractor from a car
    preset name or mapping (raising :class:`InputError` with a ``vehicle.`` field).

    Examples
    --------
    >>> from nhplan.vehicles import TRAILER_PRESETS, vehicle
    >>> rig = articulated({"preset": "truck-trailer", "hitch_offset": -0.3}, source=None,
    ...                   preset_lookup=TRAILER_PRESETS.get, car_of=vehicle)
    >>> rig.name, rig.hitch_offset, rig.trailers[0].length
    ('truck-trailer (modified)', -0.3, 8.0)
    """
    unknown = sorted(str(k) for k in params if k not in ARTICULATED_KEYS)
    if unknown:
        _fail(f"unknown field(s) {', '.join(unknown)} of a vehicle with trailers (known: "
              f"{', '.join(ARTICULATED_KEYS)})", unknown[0], source)
    base: CarWithTrailers | None = None
    if "preset" in params:
        name = params["preset"]
        if not isinstance(name, str):
            _fail(f"must be a preset name, got {describe(name)}", "preset", source)
        base = preset_lookup(name.strip().lower().replace("_", "-"))
        if base is None:
            _fail(f"'{name}' is not a vehicle with trailers", "preset", source)
    if "name" in params and (not isinstance(params["name"], (str, int, float))
                             or isinstance(params["name"], bool)):
        _fail(f"must be text, got {describe(params['name'])}", "name", source)
    tractor = base.tractor if base is not None else None
    if "tractor" in params:
        spec = params["tractor"]
        if not isinstance(spec, (str, Mapping)):
            _fail(f"must be a car preset name or a mapping, got {describe(spec)}", "tractor",
                  source)
        try:
            tractor = car_of(spec)
        except InputError as err:
            sub = err.field.split(".", 1)[1] if err.field and "." in err.field else ""
            raise InputError(err.message, source=source,
                             field="vehicle.tractor" + (f".{sub}" if sub else "")) from None
    if tractor is None:
        _fail("give a tractor (a car preset name or car fields) or a trailer preset", "tractor",
              source)
    hitch = base.hitch_offset if base is not None else 0.0
    if "hitch_offset" in params:
        hitch = check_number(params["hitch_offset"],
                             lambda m: _fail(m, "hitch_offset", source))
    trailers: tuple[Trailer, ...] = base.trailers if base is not None else ()
    if "trailers" in params:
        given = params["trailers"]
        if not isinstance(given, (list, tuple)) or not 1 <= len(given) <= MAX_TRAILERS:
            _fail(f"must be a list of 1 to {MAX_TRAILERS} trailers, got {describe(given)}",
                  "trailers", source)
        trailers = tuple(_trailer(t, i, source) for i, t in enumerate(given))
    if not trailers:
        _fail("give the trailers (a list of 1 to 3) or a trailer preset", "trailers", source)
    if "name" in params:
        name = str(params["name"])
    elif base is not None:
        changed = [k for k in params if k not in ("preset",)]
        name = f"{base.name} (modified)" if changed else base.name
    else:
        name = "custom-trailers"
    try:
        return CarWithTrailers(tractor=tractor, hitch_offset=hitch, trailers=trailers, name=name)
    except InputError as err:
        raise InputError(err.message, source=source,
                         field=f"vehicle.{err.field}" if err.field else "vehicle") from None
