"""The bucket search finds the same master face as brute force over all faces."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fe_core.contact import ContactParameters, make_contact_workspace, pack_contact_parameters
from fe_core.contact.bucket import G_MASK, G_NENTRIES
from fe_core.contact.node_to_surface import build_grid
from fe_core.contact.quad import project_to_quad
from fe_core.contact.selection import select_face
from fe_core.contact.surface import exterior_faces

from .meshes import box_mesh, face_area_vectors

PARAMS = ContactParameters()
P = pack_contact_parameters(PARAMS)
TOL = PARAMS.inside_tolerance


def brute_select(p, x, faces, face_cap):
    """``select_face``'s ranking over every face, at rest (no velocity, no previous face):
    inside before the tolerance band, penetrated (gap < 0) before not, then smallest |gap|."""
    best, brank, bgap = -1, 4, np.inf
    for f, (n0, n1, n2, n3) in enumerate(faces):
        xi, eta, gap, *_ = project_to_quad(p[0], p[1], p[2], x, n0, n1, n2, n3)
        if abs(xi) <= 1 + TOL and abs(eta) <= 1 + TOL and abs(gap) <= face_cap[f]:
            inside = abs(xi) <= 1.0 + 1e-9 and abs(eta) <= 1.0 + 1e-9
            rank = (0 if inside else 2) + (0 if gap < 0.0 else 1)
            if rank < brank or (rank == brank and abs(gap) < abs(bgap)):
                best, brank, bgap = f, rank, gap
    return best, bgap


def bucket_select(p, x, faces, w):
    """``select_face`` for a query point ``p``: the point is appended to the nodes as the slave
    (at rest, unit mass, no previous face)."""
    xs = np.vstack([x, p])
    zero = np.zeros_like(xs)
    k = len(x)
    return select_face(
        k, -1, xs, zero, zero, np.ones(k + 1), faces, w.face_bb, w.face_cap, w.face_pen,
        w.cell_start,
        w.cell_items, w.grid, TOL, 0.0,
    )[:7]  # fmt: skip


def make_surface(seed, far_copy=False):
    """Distorted, graded box (face sizes differ by ~10x) and its exterior faces.

    With ``far_copy`` a second box far away makes the grid sparse, which selects the hashed
    buckets instead of the dense ones.
    """
    rng = np.random.default_rng(seed)
    xs = np.cumsum(np.r_[0.0, 0.2 * 1.8 ** np.arange(5)])  # graded 0.2 .. 2.1
    nodes, elems = box_mesh(xs, np.linspace(0, 1.5, 4), np.linspace(0, 1.0, 3))
    if far_copy:
        elems = np.vstack([elems, elems + len(nodes)])
        nodes = np.vstack([nodes, nodes + [40.0, -30.0, 25.0]])
    nodes += rng.uniform(-0.04, 0.04, nodes.shape)
    faces, _ = exterior_faces(elems)
    return nodes, faces, rng


def test_dense_and_hashed_buckets_are_both_used():
    p = pack_contact_parameters(PARAMS)
    for far, dense in ((False, True), (True, False)):
        x, faces, _ = make_surface(1, far_copy=far)
        work = make_contact_workspace(len(x), np.zeros(0, dtype=np.int64), faces)
        build_grid(x, np.zeros_like(x), np.zeros(0, dtype=np.int64), faces, p, 1e-3, work)
        assert (work.grid[G_MASK] < 0) == dense


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_bucket_matches_brute_force(seed):
    x, faces, rng = make_surface(seed, far_copy=seed % 2 == 1)
    v = np.zeros_like(x)
    work = make_contact_workspace(len(x), np.zeros(0, dtype=np.int64), faces)
    if seed % 3 == 0:
        work.grow(1)  # start too small: build_grid must grow and retry
    n = build_grid(x, v, np.zeros(0, dtype=np.int64), faces, P, 1e-3, work)
    assert n > 0 and work.grid[G_NENTRIES] == n
    # Points near the surface (both sides, slightly beyond face edges) plus uniform ones.
    k = rng.integers(0, len(faces), 150)
    xi, eta = rng.uniform(-1.1, 1.1, (2, 150))
    av = face_area_vectors(x, faces[k])
    nrm = av / np.linalg.norm(av, axis=1)[:, None]
    size = np.sqrt(np.linalg.norm(av, axis=1))
    n4 = (
        np.stack(
            [
                (1 - xi) * (1 - eta),
                (1 + xi) * (1 - eta),
                (1 + xi) * (1 + eta),
                (1 - xi) * (1 + eta),
            ],
            axis=1,
        )
        / 4
    )
    base = np.einsum("pa,pac->pc", n4, x[faces[k]])
    pts = base + nrm * (size * rng.uniform(-0.4, 0.4, 150))[:, None]
    lo, hi = x.min(axis=0) - 0.3, x.max(axis=0) + 0.3
    pts = np.vstack([pts, rng.uniform(lo, hi, (50, 3))])
    found = 0
    for p in pts:
        fb, _, _, gb, *_ = bucket_select(p, x, faces, work)
        fr, gr = brute_select(p, x, faces, work.face_cap)
        assert (fb < 0) == (fr < 0)
        if fr >= 0:
            found += 1
            assert fb == fr or abs(abs(gb) - abs(gr)) <= 1e-14 * (1 + abs(gr))
    assert found > 50  # the test exercises captures, not only misses


def test_projection_on_warped_face_is_closest_point():
    x = np.array([[0, 0, 0], [1, 0, 0.2], [1.1, 1, -0.1], [0, 0.9, 0.15]], dtype=float)
    rng = np.random.default_rng(3)
    for _ in range(50):
        p = rng.uniform([-0.1, -0.1, -0.3], [1.1, 1.0, 0.3])
        xi, eta, gap, nx, ny, nz = project_to_quad(p[0], p[1], p[2], x, 0, 1, 2, 3)
        if max(abs(xi), abs(eta)) > 0.98:
            continue
        # Dense sampling of the patch: no sample is closer than the projection.
        s = np.linspace(-1, 1, 201)
        a, b = np.meshgrid(s, s)
        n4 = np.stack([(1 - a) * (1 - b), (1 + a) * (1 - b), (1 + a) * (1 + b), (1 - a) * (1 + b)])
        pts = np.einsum("aij,ac->ijc", n4 / 4, x)
        dmin = np.linalg.norm(pts - p, axis=2).min()
        assert abs(gap) <= dmin + 1e-12
        # Stationarity: the residual is orthogonal to both tangents (Newton converged).
        n4p = (
            np.array(
                [
                    (1 - xi) * (1 - eta),
                    (1 + xi) * (1 - eta),
                    (1 + xi) * (1 + eta),
                    (1 - xi) * (1 + eta),
                ]
            )
            / 4
        )
        r = p - n4p @ x
        t_xi = np.array([-(1 - eta), 1 - eta, 1 + eta, -(1 + eta)]) / 4 @ x
        t_eta = np.array([-(1 - xi), -(1 + xi), 1 + xi, 1 - xi]) / 4 @ x
        assert abs(r @ t_xi) < 1e-13 and abs(r @ t_eta) < 1e-13
        assert abs(abs(gap) - np.linalg.norm(r)) < 1e-13
        assert abs(np.linalg.norm([nx, ny, nz]) - 1) < 1e-14


def test_reused_grid_finds_the_faces_a_fresh_grid_finds_while_the_surface_moves():
    """build_grid(reuse=True) keeps its grid while every face box stays inside its grown one
    and rebuilds it when one leaves; at every step the closest face of each query point is the
    one of a fresh grid, bit for bit."""
    x0, faces, rng = make_surface(11)
    nodes = np.unique(faces)
    reused = make_contact_workspace(len(x0), np.zeros(0, dtype=np.int64), faces)
    fresh = make_contact_workspace(len(x0), np.zeros(0, dtype=np.int64), faces)
    drift = rng.normal(size=(len(x0), 3))
    drift /= np.linalg.norm(drift, axis=1)[:, None]
    no_slaves = np.zeros(0, dtype=np.int64)
    steps = 40
    found = 0
    for step in range(steps):
        # every node moves 0.004 (of faces 0.2-2.1 long) per step, each in its own direction
        x = x0 + 0.004 * step * drift
        v = np.zeros_like(x)
        build_grid(x, v, no_slaves, faces, P, 1e-3, reused, reuse=True)
        build_grid(x, v, no_slaves, faces, P, 1e-3, fresh)
        assert np.array_equal(reused.face_bb, fresh.face_bb)
        pts = x[rng.choice(nodes, 30)] + rng.normal(scale=0.05, size=(30, 3))
        for p in pts:
            hits = [bucket_select(p, x, faces, w) for w in (reused, fresh)]
            assert hits[0] == hits[1]  # face, coordinates, gap, normal: bit for bit
            found += hits[0][0] >= 0
    assert found > 300  # most query points are near a face
    assert fresh.rebins == steps
    assert 1 < reused.rebins < steps // 4  # rebuilt when boxes left their grown ones, rarely
    # a jump of a whole face length leaves every box: the next call rebuilds
    before = reused.rebins
    build_grid(x + 2.0, np.zeros_like(x), no_slaves, faces, P, 1e-3, reused, reuse=True)
    assert reused.rebins == before + 1
