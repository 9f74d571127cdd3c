"""Contact release behind thin masters (``ContactParameters.thickness_limit``) and the passive
normal force (``ContactParameters.passive``): the two contact parts of the large-distortion
remedy (docs/design.md, "Large distortion")."""

from __future__ import annotations

import numpy as np
import pytest

from fe_core.contact import ContactParameters, contact_pass, make_contact_workspace
from fe_core.contact.bucket import penetration_limits
from fe_core.contact.node_to_surface import pack_contact_parameters
from fe_core.contact.surface import exterior_faces, opposite_faces
from fe_core.element.hex8_kinematics import HEX_FACES
from fe_core.errors import InputError

# one master element, a flat box of thickness T under the plane z = 0, and one slave node
T = 0.1
BOX = np.array(
    [[-1, -1, -T], [1, -1, -T], [1, 1, -T], [-1, 1, -T],
     [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float,
)  # fmt: skip
CONN = np.arange(8, dtype=np.int64)[None, :]
TOP = np.array([[4, 5, 6, 7]], dtype=np.int64)  # zeta = +1, outward normal +z
SLAVE = np.array([8], dtype=np.int64)


def test_opposite_faces_pair_every_face_of_a_hex():
    faces, elem = exterior_faces(CONN)
    opp = opposite_faces(CONN, faces, elem)
    for f, o in zip(faces, opp, strict=True):
        i = [set(h) for h in CONN[0][HEX_FACES].tolist()].index(set(f.tolist()))
        assert set(o.tolist()) == set(CONN[0][HEX_FACES[i ^ 1]].tolist())
    with pytest.raises(InputError):
        opposite_faces(CONN, np.array([[0, 1, 2, 9]]), np.array([0]))


def test_penetration_limit_is_a_fraction_of_the_element_thickness():
    opp = opposite_faces(CONN, TOP, np.array([0]))
    out = np.zeros(1)
    penetration_limits(BOX, TOP, opp, 0.5, out)
    np.testing.assert_allclose(out, 0.5 * T, rtol=1e-12)
    flipped = BOX.copy()
    flipped[:4, 2] = +T  # the bottom pushed through the top: turned inside out
    penetration_limits(flipped, TOP, opp, 0.5, out)
    assert out[0] == 0.0


def _push(depth, limit, passive=False, v_slave=0.0, dt=1e-3):
    """Force on a slave ``depth`` below the top face of the fixed box, moving at ``v_slave``
    along z, with the capture distance (0.3 face lengths = 0.6) reaching through the box."""
    x = np.vstack([BOX, [[0.0, 0.0, -depth]]])
    v = np.zeros_like(x)
    v[8, 2] = v_slave
    mass = np.array([np.inf] * 8 + [1.0])
    p = ContactParameters(friction=0.0, thickness_limit=limit, passive=passive)
    opp = opposite_faces(CONN, TOP, np.array([0])) if limit else None
    work = make_contact_workspace(len(x), SLAVE, TOP, opp)
    f = np.zeros_like(x)
    contact_pass(x, v, mass, SLAVE, TOP, np.array([0]), np.array([0]),
                 pack_contact_parameters(p), dt, f, np.zeros(1), work)  # fmt: skip
    return f[8, 2], work


def test_a_slave_deeper_than_the_limit_is_released():
    assert _push(0.3 * T, limit=0.0)[0] > 0.0  # without the limit: pushed out
    assert _push(0.3 * T, limit=0.5)[0] > 0.0  # within half the thickness: still in contact
    assert _push(0.7 * T, limit=0.0)[0] > 0.0  # caught through the box
    assert _push(0.7 * T, limit=0.5)[0] == 0.0  # released
    with pytest.raises(InputError):  # the limit needs the opposite faces
        x = np.vstack([BOX, [[0.0, 0.0, -0.1 * T]]])
        p = pack_contact_parameters(ContactParameters(thickness_limit=0.5))
        work = make_contact_workspace(len(x), SLAVE, TOP)
        contact_pass(x, np.zeros_like(x), np.ones(9), SLAVE, TOP, np.array([0]), np.array([0]),
                     p, 1e-3, np.zeros_like(x), np.zeros(1), work)  # fmt: skip


def test_passive_contact_does_not_expel_a_resting_penetrated_node():
    # a node found 0.01 T inside at rest: the penalty spring would push it out (energy from
    # nowhere); the passive force has nothing to stop (no closing motion) and stays zero
    assert _push(0.01 * T, limit=0.0)[0] > 0.0
    assert _push(0.01 * T, limit=0.0, passive=True)[0] == 0.0


def test_passive_contact_never_does_net_positive_normal_work():
    """A node dropped on the fixed face bounces: the contact's normal work over the episode is
    negative or zero with ``passive`` (measured trapezoidally, as the kernel does), while the
    plain penalty contact with a step that shrinks during the contact returns more than it took.
    """

    def bounce(passive):
        dt0, m = 1e-3, 1.0
        x = np.vstack([BOX, [[0.0, 0.0, 0.002]]])
        v = np.zeros_like(x)
        v[8, 2] = -1.0
        mass = np.array([np.inf] * 8 + [m])
        p = pack_contact_parameters(
            ContactParameters(friction=0.0, predictive=0.0, penalty_scale=0.5, passive=passive)
        )
        work = make_contact_workspace(len(x), SLAVE, TOP)
        ke0 = 0.5 * m * v[8, 2] ** 2
        for k in range(400):
            dt = dt0 * (0.6 if k > 4 else 1.0)  # the step drops while the node is inside
            f = np.zeros_like(x)
            contact_pass(x, v, mass, SLAVE, TOP, np.array([0]), np.array([0]), p, dt, f,
                         np.zeros(1), work)  # fmt: skip
            v[8] += dt * f[8] / m
            x[8] += dt * v[8]
            if x[8, 2] > 0.002:
                break
        return 0.5 * m * v[8, 2] ** 2 / ke0

    assert bounce(passive=False) > 1.2  # the stiffer spring returns more energy than it stored
    assert bounce(passive=True) <= 1.0 + 1e-12
