"""Obstacle boxes: the segment queries the prey's avoidance uses, and the scene's boxes."""

from __future__ import annotations

import numpy as np
import pytest

from pymodel.sim.obstacles import Obstacles

# two unit cubes: [2, 3] x [0, 1] x [0, 1] and [5, 6] x [0, 1] x [0, 1]
TWO = Obstacles(np.array([[2.0, 0, 0], [5.0, 0, 0]]), np.array([[3.0, 1, 1], [6.0, 1, 1]]))


def test_first_hit_finds_the_nearest_face_entered_and_its_axis():
    p = np.array([0.0, 0.5, 0.5])
    assert TWO.first_hit(p, np.array([1.0, 0, 0]), 10.0) == (0, 0, pytest.approx(2.0))
    assert TWO.first_hit(p, np.array([1.0, 0, 0]), 1.9) is None, "the face lies beyond the look-ahead"
    assert TWO.first_hit(np.array([4.0, 0.5, 0.5]), np.array([1.0, 0, 0]), 10.0)[0] == 1
    assert TWO.first_hit(np.array([4.0, 0.5, 0.5]), np.array([-1.0, 0, 0]), 10.0) == (0, 0, pytest.approx(1.0))
    # from above, straight down onto the top face: the normal is z
    hit = TWO.first_hit(np.array([2.5, 0.5, 3.0]), np.array([0, 0, -1.0]), 5.0)
    assert hit == (0, 2, pytest.approx(2.0))
    # diagonal in x-y: enters through the y = 0 face of the first cube
    d = np.array([1.0, 1.0, 0]) / np.sqrt(2)
    k, axis, s = TWO.first_hit(np.array([1.5, -1.0, 0.5]), d, 10.0)
    assert (k, axis) == (0, 1) and s == pytest.approx(np.sqrt(2))


def test_first_hit_misses_parallel_paths_and_ignores_a_box_it_starts_in():
    assert TWO.first_hit(np.array([0.0, 1.5, 0.5]), np.array([1.0, 0, 0]), 10.0) is None  # passes beside
    grazing = TWO.first_hit(np.array([0.0, 1.0, 0.5]), np.array([1.0, 0, 0]), 10.0)  # along the y = 1 face
    assert grazing[2] == pytest.approx(2.0)
    assert TWO.first_hit(np.array([2.5, 0.5, 0.5]), np.array([1.0, 0, 0]), 10.0)[0] == 1
    assert TWO.first_hit(np.array([0.0, 0.5, 0.5]), np.array([-1.0, 0, 0]), 10.0) is None  # flying away
    assert Obstacles.none().first_hit(np.zeros(3), np.array([1.0, 0, 0]), 10.0) is None


def test_containing_and_inflated():
    assert TWO.containing(np.array([2.5, 0.5, 0.5])).tolist() == [0]
    assert TWO.containing(np.array([4.0, 0.5, 0.5])).size == 0
    grown = TWO.inflated(1.0)
    assert grown.containing(np.array([4.0, 0.5, 0.5])).tolist() == [0, 1]
    np.testing.assert_array_equal(grown.lo[0], [1.0, -1, -1])
    assert len(grown) == 2 and len(Obstacles.none()) == 0
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        Obstacles(np.zeros((2, 3)), np.zeros((3, 3)))


def test_scene_boxes_are_the_buildings_and_leave_out_markings_and_planes():
    import mujoco

    from pymodel.sim.render import SceneRenderer
    from pymodel.sim.scenes import build_scene
    info = build_scene("urban", 0, 64, 48)
    ren = SceneRenderer(info, 64, 48)
    try:
        m, d = ren.model, ren.data
        boxes = ren.static_boxes(min_top_m=1.0)
        assert np.all(boxes.hi[:, 2] > 1.0) and len(boxes) > 30
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
        for g, name in enumerate(names):
            if name.startswith("bld"):  # axis-aligned: the box is the geom itself
                lo, hi = d.geom_xpos[g] - m.geom_size[g], d.geom_xpos[g] + m.geom_size[g]
                assert np.any(np.all(np.isclose(boxes.lo, lo) & np.isclose(boxes.hi, hi), axis=1)), name
        n_bld = sum(n.startswith("bld") for n in names)
        n_tall = sum(n.startswith(("bld", "roof", "pole", "lamp", "car", "cabin")) for n in names)
        assert n_bld <= len(boxes) <= n_tall, "markings, walkways and the ground are not obstacles"
        # the sight line: through a building, occluded; in the open street, clear
        big = int(np.argmax(np.prod(boxes.hi - boxes.lo, axis=1)))
        c = 0.5 * (boxes.lo[big] + boxes.hi[big])
        eye = np.array([c[0], boxes.lo[big][1] - 20.0, 5.0])
        for prey, hidden in [(c, True), (np.array([c[0], boxes.hi[big][1] + 10.0, 5.0]), True),
                             (np.array([c[0], boxes.lo[big][1] - 10.0, 5.0]), False)]:
            ren.set_poses(eye, np.eye(3), prey, np.eye(3), np.zeros(4))
            assert ren.prey_occluded(eye) == hidden, prey
    finally:
        ren.close()
