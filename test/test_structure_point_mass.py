"""CONM2-style concentrated masses: the (6, 6) node mass matrix against the kinetic
energy of a rigid body, T = ½ m |v + θ̇ × r|² + ½ θ̇ᵀ J θ̇ (offset r, inertia J about
the mass centre)."""
import numpy as np
from hypothesis import given, settings, strategies as st

from solver_core.structure import PointMass

finite = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(st.lists(finite, min_size=3, max_size=3), st.lists(finite, min_size=6, max_size=6),
       st.floats(0.01, 10.0), st.lists(finite, min_size=6, max_size=6))
def test_point_mass_matrix_is_rigid_body_kinetic_energy(offset, velocity, mass, inertia_terms):
    a = np.array(inertia_terms).reshape(2, 3)
    inertia = a.T @ a + 0.1 * np.eye(3)                  # symmetric positive definite
    point = PointMass(node=0, mass=mass, offset=np.array(offset), inertia=inertia)
    v, omega = np.array(velocity[:3]), np.array(velocity[3:])
    centre_velocity = v + np.cross(omega, np.array(offset))
    expected = 0.5 * mass * centre_velocity @ centre_velocity + 0.5 * omega @ inertia @ omega
    q = np.concatenate([v, omega])
    assert np.isclose(0.5 * q @ point.matrix() @ q, expected, rtol=1e-12, atol=1e-12)
