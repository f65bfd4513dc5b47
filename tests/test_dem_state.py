"""Full-state save/load, bit-for-bit restarts, and the Layer dataset (issue 2)."""
import numpy as np
from dem_helpers import rain_layer
from incline.dem.state import (layer_dataset, load_state, save_state, simulation_from_layer,
                               state_dataset)
from incline.io import read_netcdf, write_netcdf

STATE_ARRAYS = ("x", "y", "vx", "vy", "w", "radius", "mass", "fixed", "img", "fx", "fy", "tq",
                "extfx", "extfy")


def _moving_layer(seed=1):
    """Grains falling and colliding on a 25-degree slope, crossing the periodic boundary."""
    sim = rain_layer(n=90, L=12.0, seed=seed, alpha=25.0)
    mob = sim.fixed == 0
    sim.vx[mob] = 2.0
    sim.run(2500)
    assert np.any(sim.img[mob] != 0)       # some grains went through x = L
    assert np.count_nonzero(sim.xi) > 20   # loaded tangential springs
    return sim


def _springs(sim):
    keep = sim.xi != 0.0
    return sim.pi[keep], sim.pj[keep], sim.xi[keep]


def _settled(seed, n=60, L=10.0):
    sim = rain_layer(n=n, L=L, seed=seed)
    sim.run(2000)
    assert sim.run_to_static(150.0, gamma=2.0) == "static"
    return sim


def test_state_round_trip_is_exact(tmp_path):
    sim = _moving_layer()
    sim.set_external_force(np.linspace(0, 0.1, sim.n), np.zeros(sim.n))
    p = save_state(sim, tmp_path / "state.nc", config={"a": 1}, seed=3)
    back = load_state(p)
    for k in STATE_ARRAYS:
        assert np.array_equal(getattr(back, k), getattr(sim, k)), k
    for a, b in zip(_springs(back), _springs(sim)):
        assert np.array_equal(a, b)
    assert (back.time, back.step, back.L, back.alpha, back.dt) == (sim.time, sim.step, sim.L, sim.alpha, sim.dt)
    assert back.model == sim.model
    assert (back.skin, back.y_lo, back.y_hi, back.max_overlap_frac) == (
        sim.skin, sim.y_lo, sim.y_hi, sim.max_overlap_frac)
    ds = read_netcdf(p)
    for a in ("incline_version", "git_commit", "config_sha256", "created"):
        assert a in ds.attrs
    assert ds.attrs["seed"] == 3


def test_restart_follows_the_same_trajectory_bit_for_bit(tmp_path):
    straight = _moving_layer()
    resumed = _moving_layer()
    straight.run(3000)
    resumed.run(1500)
    path = save_state(resumed, tmp_path / "half.nc")
    resumed = load_state(path)
    resumed.run(1500)
    assert straight.n_rebuilds > 0  # lists were rebuilt along the way (at other steps after the restart)
    for k in ("x", "y", "vx", "vy", "w", "img", "fx", "fy", "tq"):
        assert np.array_equal(getattr(resumed, k), getattr(straight, k)), k
    for a, b in zip(_springs(resumed), _springs(straight)):
        assert np.array_equal(a, b)
    assert resumed.step == straight.step == 2500 + 3000
    # and so are the Layer datasets written at the end
    la = layer_dataset(straight, prep="RL", seed=1, outcome="flowing")
    lb = layer_dataset(resumed, prep="RL", seed=1, outcome="flowing")
    assert la.identical(lb)


def test_restart_during_relaxation_with_global_damping(tmp_path):
    a = _moving_layer(seed=2)
    b = _moving_layer(seed=2)
    a.run(2000, gamma=2.0)
    b.run(1000, gamma=2.0)
    b = load_state(save_state(b, tmp_path / "s.nc"))
    b.run(1000, gamma=2.0)
    for k in ("x", "y", "vx", "vy", "w"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k


def test_layer_dataset_has_the_conventions_names_and_attrs(tmp_path):
    sim = _settled(seed=5)
    ds = layer_dataset(sim, prep="RL", seed=5, outcome="static")
    per_grain = ("x", "y", "radius", "mass", "fixed")
    per_contact = ("contact_i", "contact_j", "nx", "ny", "fn", "ft")
    for v in per_grain:
        assert ds[v].dims == ("grain",)
    for v in per_contact:
        assert ds[v].dims == ("contact",)
    for name, var in ds.variables.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    for a in ("alpha", "mu", "kn", "kt", "L", "dt", "seed", "prep", "outcome", "h"):
        assert a in ds.attrs, a
    assert ds.attrs["prep"] == "RL" and ds.attrs["outcome"] == "static"
    assert ds.attrs["kt"] == sim.model.kt and ds.attrs["dt"] == sim.dt
    assert 3.0 < ds.attrs["h"] < 8.0   # 60 grains over L = 10: about 5 <d> thick
    assert np.all(ds["fixed"].values[:sim.n] == sim.fixed)
    # the sign conventions: force of i on j is fn n + ft t, torque -radius * ft on both;
    # with gravity they balance on every grain of the static layer
    i, j = ds["contact_i"].values, ds["contact_j"].values
    nx, ny, fn, ft = (ds[k].values for k in ("nx", "ny", "fn", "ft"))
    assert np.all(fn > 0)
    F = np.c_[fn * nx - ft * ny, fn * ny + ft * nx]
    net = np.zeros((sim.n, 2))
    tq = np.zeros(sim.n)
    np.add.at(net, j, F)
    np.add.at(net, i, -F)
    r = ds["radius"].values
    np.add.at(tq, i, -r[i] * ft)
    np.add.at(tq, j, -r[j] * ft)
    mob = ds["fixed"].values == 0
    m = ds["mass"].values
    net[:, 1] -= m  # alpha = 0: gravity (0, -m)
    assert np.max(np.hypot(*net[mob].T) / m[mob]) < 1e-4   # the static criterion's force_tol
    assert np.max(np.abs(tq[mob]) / (m[mob] * r[mob])) < 1e-4
    # written file: provenance attributes
    p = write_netcdf(ds, tmp_path / "layer.nc", config={"n": 60}, prep="RL", seed=5)
    back = read_netcdf(p)
    for a in ("incline_version", "git_commit", "config_sha256", "created"):
        assert a in back.attrs
    # and a Simulation rebuilt from the Layer has the same state, springs and forces
    s2 = simulation_from_layer(back)
    for k in ("x", "y", "radius", "mass", "fixed", "vx", "vy", "w"):
        assert np.array_equal(getattr(s2, k), getattr(sim, k)), k
    c1, c2 = sim.contacts(), s2.contacts()
    for k in ("i", "j", "xi"):
        assert np.array_equal(c1[k], c2[k]), k
    # the stored forces were evaluated mid-step, with the half-step velocities of velocity
    # Verlet; the rebuilt ones with the full-step velocities: they differ by the damping of
    # the last half kick, eta dt/2 |F_unbalanced|/m < 10 * 1e-3 * 1e-4 for a static layer
    np.testing.assert_allclose(c2["fn"], c1["fn"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(c2["ft"], c1["ft"], rtol=0, atol=1e-6)


def test_same_seed_gives_identical_layer_files(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")  # pins `created`, the only timestamp
    paths = []
    for k, seed in enumerate((9, 9, 10)):
        sim = _settled(seed=seed, n=40, L=8.0)
        ds = layer_dataset(sim, prep="RL", seed=seed, outcome="static")
        paths.append(write_netcdf(ds, tmp_path / f"l{k}.nc", config={"seed": seed}, seed=seed))
    a, b, c = (read_netcdf(p) for p in paths)
    assert a.identical(b)  # data, names and every attribute
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert not np.array_equal(a["x"].values, c["x"].values)


def test_state_dataset_keeps_only_loaded_springs():
    sim = _moving_layer()
    ds = state_dataset(sim)
    assert ds.sizes["spring"] == np.count_nonzero(sim.xi)
    assert ds.attrs["kind"] == "incline-dem-state"


def test_export_xyz_and_lammps_files_round_trip(tmp_path, capsys):
    from incline.cli import main
    from incline.dem import export
    sim = _moving_layer()
    p = write_netcdf(layer_dataset(sim, prep="RL", seed=1, outcome="flowing"), tmp_path / "l.nc")
    assert main(["export", str(p), "--xyz", str(tmp_path / "l.xyz"),
                 "--lammps", str(tmp_path / "lmp")]) == 0
    got = export.read_xyz(tmp_path / "l.xyz")
    for k in ("x", "y", "radius", "mass", "vx", "vy", "w", "fixed"):
        assert np.array_equal(got[k], getattr(sim, k)), k   # 17 digits: exact
    assert got["species"].count("S") == int(sim.fixed.sum())
    assert f'Lattice="{sim.L!r} 0.0 0.0' in got["header"] and 'pbc="T F F"' in got["header"]
    # the data file: one atom line per grain, diameters and per-area densities exact
    lines = (tmp_path / "lmp" / export.DATA_NAME).read_text().splitlines()
    k0 = lines.index("Atoms # sphere") + 2
    rows = np.array([ln.split() for ln in lines[k0:k0 + sim.n]], float)
    assert np.array_equal(rows[:, 0], np.arange(1, sim.n + 1))
    assert np.array_equal(rows[:, 2], 2 * sim.radius)
    np.testing.assert_allclose(rows[:, 3] * np.pi * sim.radius ** 2, sim.mass, rtol=1e-15)  # two roundings
    assert np.array_equal(rows[:, 4], sim.x) and np.array_equal(rows[:, 5], sim.y)
    script = (tmp_path / "lmp" / export.SCRIPT_NAME).read_text()
    assert "gran/hooke/history 1000.0 500.0" in script and "nve/sphere disc" in script
    # bad input: one clear line, exit status 2
    assert main(["export", str(p)]) == 2
    assert main(["export", str(tmp_path / "missing.nc"), "--xyz", "a.xyz"]) == 2
    assert main(["export", str(p), "--lammps", str(tmp_path / "l.xyz")]) == 2
    err = capsys.readouterr().err
    assert "nothing to export" in err and "no such file" in err and "not a directory" in err
