"""Dataset conventions of docs/conventions.md in code: names, units, provenance, writing.

Every netCDF file of the study is written through :func:`write_netcdf`, which adds the
global provenance attributes (``incline_version``, ``git_commit``, ``config_sha256``,
``created``, wildcards), encodes floats as float64 with zlib, and writes atomically
(temporary file then rename) so that a killed job never leaves a truncated output.

``created`` is the only attribute that changes between two identical runs; set
``SOURCE_DATE_EPOCH`` to pin it.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import importlib.util
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__

UNITLESS = "1"
REDUCED_UNITS = {
    "length": "<d>",
    "mass": "<m>",
    "time": "sqrt(<d>/g)",
    "force": "<m> g",
    "stress": "<m> g / <d>",
    "energy": "<m> g <d>",
    "stiffness": "<m> g / <d>",
}


def attrs(units: str, long_name: str, **extra) -> dict:
    """CF attributes of a variable; ``units`` is "1" for reduced or dimensionless ones,
    with the reduced unit recorded in ``reduced_units`` (pass a key of REDUCED_UNITS or a
    unit string; "degree" stays a real unit)."""
    out = {"long_name": long_name}
    if units in REDUCED_UNITS:
        out["units"] = UNITLESS
        out["reduced_units"] = REDUCED_UNITS[units]
    else:
        out["units"] = units
    out.update(extra)
    return out


def git_commit() -> str:
    """The git commit of the source tree, or "unknown" outside a checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=here,
                             capture_output=True, text=True, timeout=5)
        if out.returncode == 0:
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def config_sha256(config) -> str:
    """SHA-256 of a config mapping, serialised canonically (sorted keys)."""
    blob = json.dumps(config, sort_keys=True, default=_jsonable).encode()
    return hashlib.sha256(blob).hexdigest()


def source_hash(*modules) -> str:
    """SHA-256 (16 hex digits) of the source files of some modules (a package: every .py
    file of its folder)."""
    digest = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        origin = Path(spec.origin)
        files = sorted(origin.parent.glob("*.py")) if origin.name == "__init__.py" else [origin]
        for f in files:
            digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def _jsonable(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def created() -> str:
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    t = (_dt.datetime.fromtimestamp(int(epoch), _dt.timezone.utc) if epoch
         else _dt.datetime.now(_dt.timezone.utc))
    return t.replace(microsecond=0).isoformat().replace("+00:00", "Z")


def provenance(config=None, **wildcards) -> dict:
    """Global attributes required by docs/conventions.md."""
    out = {
        "Conventions": "CF-1.10",
        "incline_version": __version__,
        "git_commit": git_commit(),
        "config_sha256": config_sha256(config if config is not None else {}),
        "created": created(),
    }
    for k, v in wildcards.items():
        out[k] = v
    return out


def _encoding(ds: xr.Dataset) -> dict:
    enc = {}
    for name, var in ds.variables.items():
        if var.dtype.kind == "f":
            enc[name] = {"dtype": "float64", "zlib": True, "complevel": 4}
        elif var.dtype.kind in "iu":
            enc[name] = {"zlib": True, "complevel": 4}
    return enc


def _clean_attrs(a: dict) -> dict:
    out = {}
    for k, v in a.items():
        if isinstance(v, bool) or isinstance(v, np.bool_):
            v = int(v)
        elif v is None:
            v = ""
        elif isinstance(v, (dict, list, tuple)) and not (
                isinstance(v, (list, tuple)) and all(isinstance(e, (int, float)) for e in v)):
            v = json.dumps(v, sort_keys=True, default=_jsonable)
        out[k] = v
    return out


def write_netcdf(ds: xr.Dataset, path, config=None, **wildcards) -> Path:
    """Write ``ds`` to ``path`` atomically, adding provenance attributes.

    Attributes already on ``ds`` win over the defaults except ``created``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = ds.copy()
    prov = provenance(config, **wildcards)
    merged = dict(prov)
    merged.update({k: v for k, v in ds.attrs.items() if k != "created"})
    merged["created"] = prov["created"]
    ds.attrs = _clean_attrs(merged)
    for v in ds.variables.values():
        v.attrs = _clean_attrs(v.attrs)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def check_output(path, option="--out") -> Path:
    """Refuse, before any work, an output path that cannot be written: an existing
    directory, a parent that is not a directory, or a folder without write permission
    (InputError naming the option)."""
    from .errors import InputError
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{option} {path}: is an existing directory, not a file")
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{option} {path}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: the folder {parent} is not writable")
    if p.exists() and not os.access(p, os.W_OK) and not os.access(p.parent, os.W_OK):
        raise InputError(f"{option} {path}: not writable")
    return p


def read_netcdf(path) -> xr.Dataset:
    """Open a dataset fully into memory (the file is closed on return)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()
