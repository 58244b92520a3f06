"""The independent verifier on articulated paths: every body, hitch angles, hitch points, slip."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
import shapely
from numpy.typing import ArrayLike, NDArray

import nhplan
from nhplan import Bounds, World
from nhplan.vehicles import CarWithTrailers, vehicle


def _model(name: str) -> CarWithTrailers:
    model = vehicle(name)
    assert isinstance(model, CarWithTrailers)
    return model


def _path(model: CarWithTrailers, start: list[float],
          pieces: list[tuple[int, float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """States every 5 cm along (gear, curvature, length) arcs, and their gears."""
    state = model.in_line(start)
    out, gears = [state], []
    for sign, kappa, length in pieces:
        arc = model.integrate_arc(state, sign, kappa, length, 0.05)[:, 0]
        out.append(arc[1:])
        gears += [sign] * (len(arc) - 1)
        state = arc[-1:]
    states = np.vstack(out)
    gears.append(gears[-1])
    return states, np.asarray(gears, dtype=float)


def _verify(states: np.ndarray, gears: np.ndarray, world: World,
            model: object, **kw: object) -> nhplan.Verification:
    return nhplan.verify(states, gears, world, model, states[0], states[-1],  # type: ignore[arg-type]
                         check_step=0.01, **kw)  # type: ignore[arg-type]


OPEN = World(Bounds(-60, -60, 60, 60), (shapely.box(50, 50, 55, 55),))


@pytest.mark.parametrize("name", ["car-trailer", "truck-trailer", "tug-2"])
def test_integrated_paths_pass(name: str) -> None:
    model = _model(name)
    k = model.max_curvature
    states, gears = _path(model, [0.0, 0.0, 0.0],
                          [(1, 0.0, 6.0), (1, 0.4 * k, 6.0), (1, 0.0, 8.0), (-1, 0.0, 2.0),
                           (1, -0.4 * k, 4.0)])
    assert model.within_limits(states).all()
    v = _verify(states, gears, OPEN, model)
    assert v.feasible, v.summary()
    assert v.check_step == 0.01 and v.checked_poses > len(states)


def test_trailer_alone_in_an_obstacle_is_a_collision() -> None:
    truck = _model("truck-trailer")
    states, gears = _path(truck, [0.0, 0.0, 0.0], [(1, 0.0, 6.0)])
    # the trailer body spans x = -9 .. 1 at the start; the tractor never reaches x < -1
    world = World(Bounds(-60, -60, 60, 60), (shapely.box(-8.5, 1.4, -8.0, 2.0),))
    v = _verify(states, gears, world, truck)
    assert v.violations["collision"] > 0 and v.violation_indices["collision"][0] == 0
    assert v.violations["hitch_angle"] == v.violations["slip"] == v.violations["hitch"] == 0


def test_jackknife_beyond_the_limit() -> None:
    truck = _model("truck-trailer")
    states, gears = _path(truck, [0.0, 0.0, 0.0], [(-1, truck.max_curvature, 14.0)])
    phi = np.abs(truck.hitch_angles(states)[:, 0])
    assert phi.max() > truck.trailers[0].max_hitch_angle  # reversing on full lock folds it
    v = _verify(states, gears, OPEN, truck)
    first = int(np.argmax(phi > truck.trailers[0].max_hitch_angle))
    assert v.violation_indices["hitch_angle"][0] in (first - 1, first)
    assert v.violations["slip"] == 0 and v.violations["collision"] == 0


def test_a_trailer_that_slides_sideways_is_slip() -> None:
    tug = _model("tug-2")
    states, gears = _path(tug, [0.0, 0.0, 0.0], [(1, 0.0, 4.0)])
    states[40, 4] += 0.02  # the second cart swung by 0.02 rad and back, its axle sliding
    v = _verify(states, gears, OPEN, tug)
    assert v.violation_indices["slip"].tolist() == [39, 40]
    assert v.violations["curvature"] == v.violations["sideways"] == 0  # the tractor is fine


@dataclass(frozen=True)
class _Shifted:
    """A model whose trailer poses are off by 2 micrometres (a broken body_poses)."""

    inner: CarWithTrailers

    def __getattr__(self, name: str) -> object:
        return getattr(self.inner, name)

    def body_poses(self, states: ArrayLike) -> NDArray[np.float64]:
        poses = self.inner.body_poses(states)
        poses[:, 1:, 0] += 2e-6
        return poses


def test_hitch_points_must_meet() -> None:
    truck = _model("truck-trailer")
    states, gears = _path(truck, [0.0, 0.0, 0.0], [(1, 0.1, 3.0)])
    assert _verify(states, gears, OPEN, truck).violations["hitch"] == 0
    v = _verify(states, gears, OPEN, _Shifted(truck))
    assert v.violations["hitch"] == len(states)


def test_goal_with_trailer_headings() -> None:
    truck = _model("truck-trailer")
    states, gears = _path(truck, [0.0, 0.0, 0.0], [(1, truck.max_curvature, 4.0)])
    end = states[-1].copy()
    ok = nhplan.verify(states, gears, OPEN, truck, states[0], end, check_step=0.01)
    end[3] += 0.01
    bad = nhplan.verify(states, gears, OPEN, truck, states[0], end, check_step=0.01)
    assert ok.feasible and bad.violations["goal"] == 1
    assert math.isfinite(ok.max_curvature)
