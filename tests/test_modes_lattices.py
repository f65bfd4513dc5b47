"""Vibration modes of free periodic lattices of identical discs against their analytic
dispersion on the periodic k-grid; rigid translations of a free periodic assembly."""
import numpy as np
import pytest

from incline.modes import DynamicalMatrix
from incline.modes.spectrum import full_spectrum
from modes_lattices import analytic_spectrum, lattice_layer


@pytest.mark.parametrize("kind, nx, ny", [("square", 6, 5), ("hex", 6, 4)])
@pytest.mark.parametrize("kt", [500.0, 0.0])
def test_lattice_spectrum_equals_dispersion(kind, nx, ny, kt):
    ds, Lx, Ly = lattice_layer(kind, nx, ny, kt=kt)
    dm = DynamicalMatrix(ds)
    assert dm.ndof == 3 * nx * ny and dm.n_floating == nx * ny and dm.n_rattlers == 0
    w, _ = full_spectrum(dm.matrix("sticking"), vectors=False)
    ref = analytic_spectrum(kind, nx, ny, Lx, Ly, kt=kt)
    np.testing.assert_allclose(w, ref, rtol=0, atol=1e-9 * ref.max())
    n_zero = int((np.abs(w) < 1e-9 * ref.max()).sum())
    # zero modes: the 2 uniform translations; without tangential springs every rotation, and
    # on the square lattice the shear of whole rows / columns (u_x at k_x = 0, u_y at k_y = 0)
    if kt > 0:
        assert n_zero == 2
    else:
        assert n_zero == nx * ny + (nx + ny if kind == "square" else 2)


def test_sliding_rule_on_a_lattice_removes_only_tangential_springs():
    """With every contact quasi-sliding (|ft| = mu fn), the sliding spectrum is the kt = 0
    lattice's (the small forces give geometric terms of the same size in both)."""
    fn = 1e-9
    ds, Lx, Ly = lattice_layer("hex", 6, 4, fn=fn, ft=0.5 * fn)
    dm = DynamicalMatrix(ds)
    assert dm.quasi_sliding.all()
    w, _ = full_spectrum(dm.matrix("sliding"), vectors=False)
    ref = analytic_spectrum("hex", 6, 4, Lx, Ly, kt=0.0)
    np.testing.assert_allclose(w, ref, rtol=0, atol=1e-6)
    w_st, _ = full_spectrum(dm.matrix("sticking"), vectors=False)
    np.testing.assert_allclose(w_st, analytic_spectrum("hex", 6, 4, Lx, Ly), rtol=0, atol=1e-6)


@pytest.mark.parametrize("rule", ["sticking", "sliding"])
def test_rigid_translation_of_a_free_periodic_assembly_is_a_zero_mode(rule):
    """A jittered lattice with arbitrary (unbalanced) contact forces: a uniform translation
    changes no contact, so it is an exact zero mode of K, whatever the forces."""
    rng = np.random.default_rng(4)
    ds, _, _ = lattice_layer("hex", 8, 6, jitter=0.02, seed=4)
    C = ds.sizes["contact"]
    fn = rng.uniform(0.5, 20.0, C)
    ds["fn"][:] = fn
    ds["ft"][:] = rng.uniform(-0.45, 0.45, C) * fn
    ds["ft"][:5] = 0.5 * fn[:5]                 # a few on the Coulomb cone
    dm = DynamicalMatrix(ds)
    assert dm.quasi_sliding.sum() == 5
    D = dm.matrix(rule)
    scale = abs(D).max()
    for direction in ((1.0, 0.0), (0.0, 1.0), (0.6, -0.8)):
        u = np.zeros(dm.ndof)
        u[0::3], u[1::3] = direction
        e = np.sqrt(dm.mass) * u                       # mass-weighted
        e /= np.linalg.norm(e)
        assert np.linalg.norm(D @ e) < 1e-12 * scale
        # and a rotation of every grain at once is not (tangential springs resist it)
    phi = np.zeros(dm.ndof); phi[2::3] = 1.0
    phi = np.sqrt(dm.mass) * phi / np.linalg.norm(np.sqrt(dm.mass) * phi)
    assert np.linalg.norm(dm.matrix("sticking") @ phi) > 1.0
    w, _ = full_spectrum(D, vectors=False)
    assert int((np.abs(w) < 1e-10 * scale).sum()) >= 2
