"""Exterior faces, plane filter, surface nodes, node-to-element map and nodal areas."""

from __future__ import annotations

import numpy as np
import pytest

from fe_core.contact import (
    exterior_faces,
    faces_on_plane,
    nodal_areas,
    node_to_element,
    surface_nodes,
)
from fe_core.errors import InputError

from .meshes import box_mesh, face_area_vectors

NX, NY, NZ = 3, 2, 4


@pytest.fixture(scope="module")
def box():
    rng = np.random.default_rng(7)
    nodes, elems = box_mesh(
        np.linspace(0, 3, NX + 1), np.linspace(0, 2, NY + 1), np.linspace(0, 4, NZ + 1)
    )
    nodes = nodes + rng.uniform(-0.15, 0.15, nodes.shape)  # distorted, still valid
    elems = elems[rng.permutation(len(elems))]
    return nodes, elems


def test_exterior_face_count_and_outward_normals(box):
    nodes, elems = box
    faces, face_elem = exterior_faces(elems)
    assert faces.dtype == np.int64 and face_elem.dtype == np.int64
    assert faces.shape == (2 * (NX * NY + NY * NZ + NZ * NX), 4)
    av = face_area_vectors(nodes, faces)
    # Closed surface: the area vectors sum to zero.
    assert np.abs(av.sum(axis=0)).max() < 1e-12 * np.abs(av).sum()
    # Every normal points away from its own element's centroid.
    centroid = nodes[elems[face_elem]].mean(axis=1)
    outward = np.einsum("ij,ij->i", nodes[faces].mean(axis=1) - centroid, av)
    assert np.all(outward > 0.0)
    # Each exterior face is a face of the element it is attributed to.
    for fc, e in zip(faces, face_elem, strict=True):
        assert set(fc) <= set(elems[e])


def test_exterior_faces_of_two_disjoint_bodies_and_errors():
    n1, e1 = box_mesh([0, 1], [0, 1], [0, 1])
    n2, e2 = box_mesh([0, 1, 2], [0, 1], [2, 3])
    elems = np.vstack([e1, e2 + len(n1)])
    faces, face_elem = exterior_faces(elems)
    assert len(faces) == 6 + 10
    assert np.sum(face_elem == 0) == 6
    with pytest.raises(InputError):
        exterior_faces(np.zeros((3, 4), dtype=np.int64))
    with pytest.raises(InputError):
        exterior_faces(np.vstack([e1, e1, e1]))  # a face in three elements


def test_faces_on_plane_and_surface_nodes(box):
    nodes, elems = box
    n0, e0 = box_mesh(
        np.linspace(0, 3, NX + 1), np.linspace(0, 2, NY + 1), np.linspace(0, 4, NZ + 1)
    )
    faces, _ = exterior_faces(e0)
    on_x0 = faces_on_plane(n0, faces, 0, 0.0, 1e-9)
    assert on_x0.sum() == NY * NZ
    on_ytop = faces_on_plane(n0, faces, 1, 2.0, 1e-9)
    assert on_ytop.sum() == NX * NZ
    sn = surface_nodes(faces)
    n_all = (NX + 1) * (NY + 1) * (NZ + 1)
    assert len(sn) == n_all - (NX - 1) * (NY - 1) * (NZ - 1)
    assert np.all(np.diff(sn) > 0)
    with pytest.raises(InputError):
        faces_on_plane(n0, faces, 3, 0.0, 1e-9)


def test_node_to_element_and_nodal_areas(box):
    nodes, elems = box
    faces, _ = exterior_faces(elems)
    sn = surface_nodes(faces)
    owner = node_to_element(elems, sn)
    assert owner.shape == sn.shape
    assert all(n in elems[e] for n, e in zip(sn, owner, strict=True))
    areas = nodal_areas(nodes, faces, len(nodes))
    total = np.linalg.norm(face_area_vectors(nodes, faces), axis=1).sum()
    assert areas.sum() == pytest.approx(total, rel=1e-12)
    interior = np.setdiff1d(np.arange(len(nodes)), sn)
    assert np.all(areas[interior] == 0.0)
    # Undistorted unit cube: each corner node carries 3 quarter faces.
    n1, e1 = box_mesh([0, 1], [0, 1], [0, 1])
    f1, _ = exterior_faces(e1)
    assert np.allclose(nodal_areas(n1, f1, 8), 0.75)
    with pytest.raises(InputError):
        node_to_element(e1, np.array([8]))


def test_subset_nodal_areas_are_bitwise_the_full_ones_at_the_subset():
    from fe_core.contact.surface import local_faces, subset_nodal_areas

    rng = np.random.default_rng(4)
    nodes, elems = box_mesh(np.linspace(0, 1, 5), np.linspace(0, 2, 4), np.linspace(0, 1, 3))
    nodes = nodes + rng.uniform(-0.05, 0.05, nodes.shape)
    faces, _ = exterior_faces(elems)
    full = nodal_areas(nodes, faces, len(nodes))
    on = np.unique(faces)
    subset = np.sort(rng.choice(on, len(on) // 2, replace=False))  # some face nodes left out
    out = np.full(len(subset), np.nan)
    subset_nodal_areas(nodes, faces, local_faces(faces, subset, len(nodes)), out)
    assert np.array_equal(out, full[subset])
