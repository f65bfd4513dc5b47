"""Hand-built Layer datasets for the tests of incline.micro, and checks that they are what
they claim (static equilibrium of every mobile grain, contacts where discs touch).

Importable from the other test files (pytest puts tests/ on sys.path).
"""
import numpy as np
import pytest

from incline.layer import make_layer_dataset

SQ3 = np.sqrt(3.0)
LATTICES = {
    # kind: (dx along a row, dy between rows, row offset of odd rows, half-angle of the two
    #        supports from the vertical in degrees or None, horizontal contacts?)
    "square": (1.0, 1.0, 0.0, None, True),
    "hex": (1.0, SQ3 / 2, 0.5, 30.0, True),
    "diamond": (np.sqrt(2.0), np.sqrt(0.5), np.sqrt(0.5), 45.0, False),
}


def layer(x, y, radius, fixed, ci, cj, fn, ft, *, L, alpha=0.0, mu=0.5, mass=None,
          outcome="static", seed=0, prep="GG", nx=None, ny=None):
    """A Layer dataset with normals from the nearest-image branch vectors (unless given)."""
    x = np.asarray(x, float); y = np.asarray(y, float)
    ci = np.asarray(ci, np.int64); cj = np.asarray(cj, np.int64)
    if nx is None:
        lx = x[cj] - x[ci]; lx -= L * np.round(lx / L)
        ly = y[cj] - y[ci]
        d = np.hypot(lx, ly)
        nx, ny = lx / d, ly / d
    mass = np.ones(x.size) if mass is None else mass
    return make_layer_dataset(x, y, radius, mass, fixed, ci, cj, nx, ny, fn, ft,
                              alpha=alpha, mu=mu, kn=1000.0, kt=500.0, L=L, dt=1e-3,
                              seed=seed, prep=prep, outcome=outcome)


def stacked_lattice(kind, M, R, *, alpha=0.0, mu=0.5, p=0.3):
    """M columns x R mobile rows of a lattice of radius-1/2 discs on a fixed row of the same
    lattice, periodic with L = M dx, in static equilibrium under g (sin alpha, -cos alpha).

    Row k (1..R) carries c_k = R - k + 1 grain weights per grain. Square: one support below
    with fn = c_k cos(alpha), ft = c_k sin(alpha), horizontal contacts with fn = p and
    ft = -(c_k + c_{k+1}) sin(alpha) / 2 (torque balance). hex and diamond (alpha = 0 only,
    frictionless): two supports at +-beta from the vertical with fn = c_k / (2 cos beta);
    hex rows also have horizontal contacts with fn = p.
    Returns (dataset, kinds) with kinds[c] in {"vertical", "horizontal", "support"}.
    """
    dx, dy, off, beta, horiz = LATTICES[kind]
    if kind != "square" and alpha != 0.0:
        raise ValueError("only the square lattice is built tilted")
    L = M * dx
    rows = np.repeat(np.arange(R + 1), M)
    cols = np.tile(np.arange(M), R + 1)
    x = (cols + 0.5) * dx + (rows % 2) * off
    y = rows * dy
    fixed = (rows == 0).astype(int)
    gid = lambda k, m: k * M + (m % M)
    s, c = np.sin(np.radians(alpha)), np.cos(np.radians(alpha))
    ci, cj, fn, ft, kinds = [], [], [], [], []
    for k in range(1, R + 1):
        load = R - k + 1
        for m in range(M):
            if beta is None:
                ci.append(gid(k - 1, m)); cj.append(gid(k, m))
                fn.append(load * c); ft.append(load * s); kinds.append("vertical")
            else:
                # odd rows sit to the right of the even rows: the two grains below are m, m+1
                # for odd k and m-1, m for even k
                below = (m, m + 1) if k % 2 else (m - 1, m)
                for mb in below:
                    ci.append(gid(k - 1, mb)); cj.append(gid(k, m))
                    fn.append(load / (2 * np.cos(np.radians(beta)))); ft.append(0.0)
                    kinds.append("support")
            if horiz:
                ci.append(gid(k, m)); cj.append(gid(k, m + 1))
                fn.append(p); ft.append(-(load + (load - 1)) * s / 2); kinds.append("horizontal")
    ds = layer(x, y, np.full(x.size, 0.5), fixed, ci, cj, fn, ft, L=L, alpha=alpha, mu=mu)
    return ds, np.array(kinds)


def jittered_layer(M, R, seed=0, *, mu=0.5, L_shift=0.0):
    """A disordered layer: a jittered hex lattice of polydisperse discs (radii in
    [0.46, 0.56]), contacts where discs overlap, random forces (not in equilibrium) with
    some contacts exactly at the Coulomb limit. For invariance and speed tests."""
    rng = np.random.default_rng(seed)
    dx, dy, off = 1.0, SQ3 / 2, 0.5
    rows = np.repeat(np.arange(R + 1), M)
    cols = np.tile(np.arange(M), R + 1)
    L = M * dx
    x = np.mod((cols + 0.5) * dx + (rows % 2) * off + rng.uniform(-0.04, 0.04, rows.size), L)
    y = rows * dy + rng.uniform(-0.04, 0.04, rows.size)
    r = rng.uniform(0.46, 0.56, rows.size)
    fixed = (rows == 0).astype(int)
    # candidate pairs: lattice neighbours (right, and the two above)
    g = rows * M + cols
    right = rows * M + (cols + 1) % M
    up_a = np.where(rows < R, (rows + 1) * M + (cols - 1 + (rows % 2)) % M, -1)
    up_b = np.where(rows < R, (rows + 1) * M + (cols + (rows % 2)) % M, -1)
    ci = np.concatenate([g, g, g]); cj = np.concatenate([right, up_a, up_b])
    ok = cj >= 0
    ci, cj = ci[ok], cj[ok]
    lx = x[cj] - x[ci]; lx -= L * np.round(lx / L)
    d = np.hypot(lx, y[cj] - y[ci])
    touch = d < r[ci] + r[cj]
    ci, cj = ci[touch], cj[touch]
    swap = rng.random(ci.size) < 0.5                      # arbitrary i/j order
    ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
    fn = rng.uniform(0.05, 3.0, ci.size)
    ft = mu * fn * rng.uniform(-1.0, 1.0, ci.size)
    at_limit = rng.random(ci.size) < 0.1
    ft[at_limit] = mu * fn[at_limit] * np.sign(ft[at_limit])
    mass = (2 * r) ** 2 / np.mean((2 * r) ** 2)
    return layer(x, y, r, fixed, ci, cj, fn, ft, L=L, alpha=12.0, mu=mu, mass=mass, seed=seed)


def net_force_and_torque(ds):
    """Unbalanced force (fx, fy) and torque of every grain (gravity included)."""
    x, y = ds.x.values, ds.y.values
    n = x.size
    a = np.radians(ds.attrs["alpha"])
    ci, cj = ds.contact_i.values, ds.contact_j.values
    nx, ny, fn, ft = ds.nx.values, ds.ny.values, ds.fn.values, ds.ft.values
    r = ds.radius.values
    Fx = fn * nx - ft * ny
    Fy = fn * ny + ft * nx
    fx = ds.mass.values * np.sin(a) + np.bincount(cj, Fx, n) - np.bincount(ci, Fx, n)
    fy = -ds.mass.values * np.cos(a) + np.bincount(cj, Fy, n) - np.bincount(ci, Fy, n)
    tq = -np.bincount(cj, r[cj] * ft, n) - np.bincount(ci, r[ci] * ft, n)
    return fx, fy, tq


def assert_static(ds, tol=1e-12):
    fx, fy, tq = net_force_and_torque(ds)
    mob = ds.fixed.values == 0
    assert np.abs(fx[mob]).max() < tol and np.abs(fy[mob]).max() < tol
    assert np.abs(tq[mob]).max() < tol
    mobil = np.abs(ds.ft.values) / (ds.attrs["mu"] * ds.fn.values)
    assert mobil.max() <= 1.0 + 1e-12


def assert_touching(ds, tol=1e-12):
    x, y, r, L = ds.x.values, ds.y.values, ds.radius.values, ds.attrs["L"]
    ci, cj = ds.contact_i.values, ds.contact_j.values
    lx = x[cj] - x[ci]; lx -= L * np.round(lx / L)
    d = np.hypot(lx, y[cj] - y[ci])
    np.testing.assert_allclose(d, r[ci] + r[cj], atol=tol)


@pytest.mark.parametrize("kind,alpha", [("square", 0.0), ("square", 10.0), ("hex", 0.0),
                                        ("diamond", 0.0)])
def test_stacked_lattices_are_static_and_touching(kind, alpha):
    ds, _ = stacked_lattice(kind, 6, 5, alpha=alpha, p=2.0)
    assert_static(ds)
    assert_touching(ds)


def test_jittered_layer_contacts_overlap():
    ds = jittered_layer(20, 8)
    x, y, r, L = ds.x.values, ds.y.values, ds.radius.values, ds.attrs["L"]
    ci, cj = ds.contact_i.values, ds.contact_j.values
    lx = x[cj] - x[ci]; lx -= L * np.round(lx / L)
    assert np.all(np.hypot(lx, y[cj] - y[ci]) < r[ci] + r[cj])
    assert ci.size > 1.5 * x.size
