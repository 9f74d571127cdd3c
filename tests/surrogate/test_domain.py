"""Hull test: grids triangulate, deterministic, inside/outside as geometry says."""

import numpy as np

from csrom.surrogate.domain import Hull


def test_grid_design_hull_is_deterministic():
    g = np.linspace(0.0, 1.0, 5)
    pts = np.array([(a, b) for a in g for b in g])  # cocircular points everywhere
    q = np.random.default_rng(0).uniform(-0.2, 1.2, (2000, 2))
    expect = np.any((q < 0) | (q > 1), axis=1)
    for _ in range(3):
        h = Hull(pts)
        assert h.method == "delaunay"
        np.testing.assert_array_equal(h.outside(q), expect)
        assert not h.outside(pts).any()


def test_triangle_and_leverage():
    tri = Hull(np.array([[0, 0], [1, 0], [0, 1], [0.2, 0.2]], dtype=float))
    assert tri.outside(np.array([[0.9, 0.9], [0.1, 0.1]])).tolist() == [True, False]
    lev = Hull(np.random.default_rng(1).uniform(0, 1, (5, 7)))  # 7 dims: leverage
    assert lev.method == "leverage" and lev.outside(np.full((1, 7), 5.0)).all()
    assert Hull(np.array([[0.0], [1.0]])).method.startswith("none")
