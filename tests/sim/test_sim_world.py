"""The simulated world and the ray caster: rooms, random rooms, targets, numba vs numpy."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ld19.sim import ROOMS, World, cast_rays, circular_room, pole_room, random_room, room
from ld19.sim.rooms import reach


def test_import_ld19_does_not_import_sim_or_numba() -> None:
    code = "import sys, ld19; assert 'ld19.sim' not in sys.modules and 'numba' not in sys.modules, sys.modules.keys()"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_import_ld19_sim_and_the_pty_do_not_import_numba() -> None:
    code = "import sys, ld19.sim, ld19.io.pty; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_segment_hit_distance_and_incidence() -> None:
    segs = np.array([[2.0, -1.0, 2.0, 1.0]])  # a wall at x = 2
    angles = np.array([0.0, math.atan2(1.0, 2.0), math.pi, math.pi / 2])
    for caster in ("numba", "numpy"):
        hits = cast_rays((0.0, 0.0), angles, segs, np.empty((0, 3)), caster=caster)  # type: ignore[arg-type]
        np.testing.assert_allclose(hits.distance[:2], [2.0, math.sqrt(5.0)])
        np.testing.assert_allclose(hits.cos_incidence[:2], [1.0, 2.0 / math.sqrt(5.0)])
        assert np.isinf(hits.distance[2:]).all()
        assert list(hits.primitive) == [0, 0, -1, -1]
        assert list(hits.cos_incidence[2:]) == [0.0, 0.0]


def test_circle_from_outside_and_inside() -> None:
    circles = np.array([[3.0, 0.0, 0.5], [0.0, 0.0, 10.0]])  # a pillar ahead, inside a round room
    hits = cast_rays((0.0, 0.0), np.array([0.0, math.pi]), np.empty((0, 4)), circles)
    np.testing.assert_allclose(hits.distance, [2.5, 10.0])
    np.testing.assert_allclose(hits.cos_incidence, [1.0, 1.0])
    assert list(hits.primitive) == [0, 1]


@given(seed=st.integers(0, 10_000), x=st.floats(-1, 1), y=st.floats(-1, 1))
def test_numba_matches_numpy(seed: int, x: float, y: float) -> None:
    world = random_room(seed)
    angles = np.linspace(-math.pi, math.pi, 361)
    circles, _ = world.all_circles()
    a = cast_rays((x, y), angles, world.segments, circles, caster="numba")
    b = cast_rays((x, y), angles, world.segments, circles, caster="numpy")
    np.testing.assert_allclose(a.distance, b.distance, rtol=1e-12)
    np.testing.assert_allclose(a.cos_incidence, b.cos_incidence, rtol=1e-9, atol=1e-12)
    hit = np.isfinite(a.distance)
    # where two primitives are hit at the same distance (a box corner) either index is right
    same = a.primitive == b.primitive
    assert same[hit].mean() > 0.98


def test_unknown_caster() -> None:
    with pytest.raises(ValueError, match="caster='gpu': expected one of numba, numpy"):
        cast_rays((0, 0), np.zeros(1), np.zeros((1, 4)), np.zeros((0, 3)), caster="gpu")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", list(ROOMS))
def test_builtin_rooms_are_closed_and_start_free(name: str) -> None:
    world = room(name)
    x, y, _ = world.start_pose
    assert world.is_free(x, y, 0.3)
    hits = cast_rays((x, y), np.linspace(0, 2 * math.pi, 720, endpoint=False), world.segments, world.all_circles()[0])
    assert np.isfinite(hits.distance).all()  # walls all round: every ray hits something
    assert room(name) is not world  # a fresh world each call


def test_unknown_room() -> None:
    with pytest.raises(ValueError, match="default"):
        room("garage")


def test_default_room_size() -> None:
    xmin, ymin, xmax, ymax = room("default").bounds()
    assert (xmax - xmin, ymax - ymin) == pytest.approx((5.0, 4.0))


def test_table_legs_are_thin() -> None:
    world = room("table_legs")
    assert len(world.circles) >= 4
    assert world.circles[:, 2].max() <= 0.03


@pytest.mark.slow
def test_random_rooms_deterministic_varied_and_free() -> None:
    assert np.array_equal(random_room(7).segments, random_room(7).segments)
    assert random_room(7).start_pose == random_room(7).start_pose
    assert not np.array_equal(random_room(7).segments, random_room(8).segments)
    for seed in range(120):
        world = random_room(seed, clearance=0.4)
        x, y, _ = world.start_pose
        assert world.is_free(x, y, 0.4), seed
        xmin, ymin, xmax, ymax = world.bounds()
        assert xmin <= x <= xmax and ymin <= y <= ymax
        # the start is inside no box: a ray from it crosses each box's 4 edges an even number of times
        for box in world.segments[4:].reshape(-1, 4, 4):
            hits = cast_rays((x, y), np.array([0.3]), box, np.empty((0, 3)))
            crossings = 0
            origin = (x, y)
            while np.isfinite(hits.distance[0]):
                crossings += 1
                step = hits.distance[0] + 1e-6
                origin = (origin[0] + step * math.cos(0.3), origin[1] + step * math.sin(0.3))
                hits = cast_rays(origin, np.array([0.3]), box, np.empty((0, 3)))
            assert crossings % 2 == 0, seed
        # and inside no circle
        inside = np.hypot(world.circles[:, 0] - x, world.circles[:, 1] - y) < world.circles[:, 2]
        assert not inside.any(), seed


def test_reach_of_a_disc_by_hand() -> None:
    # inside a round room of radius 1 m a disc of 0.5 m keeps its centre within 0.5 m of the middle (on the 2 cm
    # grid: the last grid point inside, 0.48 m, or up to one diagonal step more)
    assert reach(circular_room(1.0), 0.0, 0.0, 0.5, 2.0) == pytest.approx(0.5, abs=0.03)
    assert reach(circular_room(1.0), 0.0, 0.0, 1.1, 2.0) == 0.0  # it does not fit at all
    # the corridor is 1.6 m wide: a disc of 0.75 m goes along it as far as asked, one of 0.81 m does not fit
    assert reach(room("corridor"), 0.0, 0.0, 0.75, 2.0) == 2.0
    assert reach(room("corridor"), 0.0, 0.0, 0.81, 2.0) == 0.0
    # clearances agree with clearance, point by point
    w = random_room(3)
    pts = np.array([[1.0, 1.0], [2.5, 0.3], w.start_pose[:2]])
    assert w.clearances(pts).tolist() == [w.clearance(x, y) for x, y in pts]
    with pytest.raises(ValueError, match="limit and step must be > 0"):
        reach(w, 1.0, 1.0, 0.1, 0.0)


@pytest.mark.slow
def test_random_room_starts_are_never_in_a_pocket() -> None:
    # every start of the evaluation's rooms lets a 0.5 m disc (the widest footprint, 0.45 m, with 5 cm to spare)
    # get 2 m away; drawn with a tiny escape distance, room 93's first start is one the rule redraws
    for seed in range(100):
        w = random_room(seed)
        assert reach(w, *w.start_pose[:2], 0.5, 2.0) == 2.0, seed
    first = random_room(93, escape=0.01)
    assert reach(first, *first.start_pose[:2], 0.5, 2.0) < 2.0
    assert first.start_pose != random_room(93).start_pose
    assert np.array_equal(first.segments, random_room(93).segments)  # the same furniture, another start
    for seed in (11, 12, 17):
        w = pole_room(seed)
        assert reach(w, *w.start_pose[:2], 0.5, 2.0) == 2.0, seed
        assert w.start_pose == random_room(seed).start_pose


def test_targets_move_between_casts() -> None:
    world = circular_room(5.0)
    person = world.add_target(2.0, 0.0, radius=0.25)
    ahead = np.array([0.0])

    def cast() -> float:
        return float(cast_rays((0, 0), ahead, world.segments, world.all_circles()[0]).distance[0])

    assert cast() == pytest.approx(1.75)
    person.move(3.0, 0.0)
    assert cast() == pytest.approx(2.75)
    world.remove_target(person)
    assert cast() == pytest.approx(5.0)


def test_world_validation() -> None:
    with pytest.raises(ValueError, match="reflectivity"):
        World(segments=np.array([[0, 0, 1, 1]]), segment_reflectivity=np.array([1.5]))
    with pytest.raises(ValueError, match="radius"):
        World().add_circle(0, 0, 0)
    w = World().add_box(0, 0, 2, 1).add_circle(3, 3, 1)
    assert w.segments.shape == (4, 4) and w.circles.shape == (1, 3)
    assert w.clearance(0, 0) == pytest.approx(0.5)
    c = w.copy()
    c.add_circle(9, 9, 1)
    assert len(w.circles) == 1


def test_one_origin_per_ray() -> None:
    world = room("default")
    rng = np.random.default_rng(0)
    origins = rng.uniform(-1.0, 1.0, (500, 2))
    angles = rng.uniform(-math.pi, math.pi, 500)
    circles = world.all_circles()[0]
    a = cast_rays(origins, angles, world.segments, circles, caster="numba")
    b = cast_rays(origins, angles, world.segments, circles, caster="numpy")
    np.testing.assert_allclose(a.distance, b.distance, rtol=1e-12)
    single = [
        cast_rays(o, np.array([ang]), world.segments, circles).distance[0]
        for o, ang in zip(origins, angles, strict=True)
    ]
    np.testing.assert_allclose(a.distance, single)
    with pytest.raises(ValueError, match="origin"):
        cast_rays(np.zeros((3, 2)), angles, world.segments, circles)
