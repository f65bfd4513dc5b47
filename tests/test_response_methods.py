"""The response methods behind one interface: one registry for respond(), the command line
and the config schema; every solver's force changes obey the sum rules; the modules of
the methods import one way only, and micro/ reaches the contact law without them."""
import ast
import pathlib

import numpy as np
import pytest
import yaml

from incline import cli
from incline.response import respond
from incline.response.methods import METHODS, SOLVERS, make_solver
from incline.response.solver import Block, ForceChanges, ResponseOptions
from incline.response.synthetic import jittered_packing

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "incline"


def _method_choices(command):
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    parser = sub.choices[command]
    return tuple(next(a for a in parser._actions if a.dest == "method").choices)


def test_registry_cli_and_config_schema_agree():
    assert METHODS == ("linear", "incremental", "dynamic")
    assert all(SOLVERS[m].name == m for m in METHODS)
    assert _method_choices("respond") == METHODS
    assert _method_choices("respond-batch") == METHODS
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    method = schema["$defs"]["params"]["properties"]["method"]
    assert tuple(method["enum"]) == METHODS
    assert method["default"] in METHODS


def test_unknown_method_is_refused_naming_the_allowed_ones():
    ds = jittered_packing(8, 5, seed=0)
    with pytest.raises(ValueError, match="method must be one of .*'linear', 'incremental', 'dynamic'"):
        respond(ds, [0.0], 1, method="elastic")
    with pytest.raises(ValueError, match="method must be one of"):
        make_solver("elastic", ds, ResponseOptions(eps=0.01, reg=1e-9))


@pytest.mark.parametrize("method", ["linear", "incremental"])
def test_solver_force_changes_carry_the_load(method):
    """Each (load, theta) is covered once by the blocks, and the force changes of every
    contact on the load grain add up to the applied force F0 (sin theta, -cos theta) in
    the simulation frame, i.e. f_t = F0 sin theta, f_n = F0 cos theta: the load is carried."""
    from incline.response.api import _with_frame
    ds = _with_frame(jittered_packing(16, 8, seed=2, frac_sliding=0.1))
    solver = make_solver(method, ds, ResponseOptions(eps=0.01, reg=1e-9))
    thetas = np.array([0.0, 30.0, -60.0])
    grains = np.flatnonzero(solver.lr.dof >= 0)[-2:]
    F0 = 0.05
    fc = solver.point_loads(grains, thetas, F0)
    assert isinstance(fc, ForceChanges) and len(fc.blocks) == grains.size
    ci, cj = solver.lr.ci, solver.lr.cj
    for g, grain in enumerate(grains):
        covered = np.zeros(thetas.size, int)
        for block in fc.blocks[g]:
            assert isinstance(block, Block)
            covered[block.theta] += 1
            f_t = np.atleast_2d(block.f_t); f_n = np.atleast_2d(block.f_n)
            # the force of i on j acts on j; on i the opposite: the load grain's contacts
            on = np.where(cj == grain, 1.0, 0.0) - np.where(ci == grain, 1.0, 0.0)
            th = np.deg2rad(thetas[block.theta])
            # its contacts push back what the load pushes in
            np.testing.assert_allclose(-(f_t @ on), F0 * np.sin(th), atol=1e-9)
            np.testing.assert_allclose(-(f_n @ on), F0 * np.cos(th), atol=1e-9)
        assert (covered == 1).all()


def _relative_imports(path):
    """Modules imported by ``path`` relative to its package (``.x``), and absolute ones."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            out.add("." * node.level + (node.module or ""))
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_methods_import_one_way():
    """solver <- linear <- incremental; dynamic beside them; only methods (the registry)
    and api above: no cycle, and no method imports the registry or the entry points."""
    forbidden = {
        "solver.py": {".linear", ".incremental", ".dynamic", ".methods", ".api"},
        "linear.py": {".incremental", ".dynamic", ".methods", ".api"},
        "incremental.py": {".dynamic", ".methods", ".api"},
        "dynamic.py": {".linear", ".incremental", ".methods", ".api"},
        "methods.py": {".api"},
    }
    for name, bad in forbidden.items():
        got = _relative_imports(SRC / "response" / name)
        assert not (got & bad), (name, got & bad)
    api = (SRC / "response" / "api.py").read_text()
    assert "importlib" not in api and "hasattr" not in api


def test_micro_uses_the_contact_law_not_the_response():
    for path in (SRC / "micro").glob("*.py"):
        assert not any("response" in m for m in _relative_imports(path)), path.name
    assert "on_cone" in (SRC / "micro" / "analysis.py").read_text()
    assert "response" not in " ".join(_relative_imports(SRC / "contact_law.py"))
