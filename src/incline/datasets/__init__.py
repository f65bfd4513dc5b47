"""The study's datasets, one module per kind: what each kind must hold, and its checks.

Every dataset the study writes carries a global attribute ``kind`` (one of :data:`KINDS`),
set by the function that builds it (:func:`stamp`), and every read of a file by ``incline``
goes through :func:`read` (or :func:`read_attrs`), which checks the kind and the kind's
contract (required variables and attributes, and for a Layer its values:
:mod:`.layer`). A file that cannot be read, or is of another kind, gives one
:class:`~incline.errors.InputError` naming the file.

Files written before ``kind`` existed have none: they are recognised by their variables
(the first kind of :data:`KINDS`, most specific first, whose required variables the file
holds: a MicroAggregate holds every Micro variable, a Summary those of several kinds) and
then checked like any other. The builders live with the science (the module of each kind names its builder).
"""
from __future__ import annotations

import importlib
from pathlib import Path

import xarray as xr

from ..errors import InputError

KIND_ATTR = "kind"
# kind -> module of incline.datasets holding its contract; most specific first (recognise)
KINDS = {
    "Outcomes": "outcomes",
    "Summary": "summary",
    "MicroAggregate": "micro_aggregate",
    "Micro": "micro",
    "Fit": "fit",
    "Profiles": "profiles",
    "Response": "response",
    "AlphaC": "alpha_c",
    "Layer": "layer",
    # kinds new with the stamp (never written without it): last, so that an older file is
    # never taken for one of them
    "ModesAggregate": "modes_aggregate",
    "Modes": "modes",
    "ElasticDirectAggregate": "elastic_direct_aggregate",
    "ElasticDirect": "elastic_direct",
    "AlphaCStudy": "alpha_c_study",
}


class DatasetError(InputError):
    """A file that cannot be read, is of the wrong kind, or breaks its kind's contract."""


def contract(kind: str):
    """The module of ``kind``: its required VARIABLES and ATTRS, and where values matter,
    ``validate(ds, **options)``."""
    if kind not in KINDS:
        raise ValueError(f"unknown dataset kind {kind!r}; one of {sorted(KINDS)}")
    return importlib.import_module(f"{__name__}.{KINDS[kind]}")


def stamp(ds: xr.Dataset, kind: str) -> xr.Dataset:
    """Write ``kind`` on ``ds`` (in place) and return it."""
    contract(kind)
    ds.attrs[KIND_ATTR] = kind
    return ds


def recognise(variables) -> str | None:
    """The kind of a file without ``kind`` attribute, from its variable names (module
    docstring), or None when no single kind fits."""
    have = set(variables)
    for kind in KINDS:
        if set(contract(kind).VARIABLES) <= have:
            return kind
    return None


def kind_of(ds: xr.Dataset) -> str | None:
    """The ``kind`` attribute of ``ds``, or the recognised kind of an older file."""
    k = ds.attrs.get(KIND_ATTR)
    return str(k) if k is not None else recognise(ds.variables)


def check(ds: xr.Dataset, kind: str, source="dataset", **options) -> xr.Dataset:
    """Raise DatasetError unless ``ds`` is a valid dataset of ``kind`` (``options`` go to
    the kind's ``validate``); return ``ds``."""
    mod = contract(kind)
    found = kind_of(ds)
    if found != kind:
        what = (f"a {found} dataset" if found else
                "not a dataset of this study (no 'kind' attribute and no known set of variables)")
        raise DatasetError(f"{source}: expected a {kind} dataset, got {what}")
    missing = [v for v in mod.VARIABLES if v not in ds.variables]
    if missing:
        raise DatasetError(f"{source}: {kind} dataset lacks variables {missing}")
    missing = [a for a in mod.ATTRS if a not in ds.attrs]
    if missing:
        raise DatasetError(f"{source}: {kind} dataset lacks attributes {missing}")
    try:
        if hasattr(mod, "validate"):
            mod.validate(ds, **options)
    except ValueError as exc:
        raise DatasetError(f"{source}: {exc}") from None
    return ds


def _open(path) -> xr.Dataset:
    p = Path(path)
    if not p.exists():
        raise DatasetError(f"{path}: no such file")
    if p.is_dir():
        raise DatasetError(f"{path}: is a directory, not a netCDF file")
    try:
        return xr.open_dataset(p, engine="netcdf4")
    except Exception as exc:   # netCDF4/HDF5 raise OSError, ValueError, RuntimeError, ...
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DatasetError(f"{path}: unreadable netCDF file ({msg})") from None


def file_kind(path) -> str | None:
    """The kind of the file ``path`` (:func:`kind_of`; its data not read)."""
    with _open(path) as ds:
        return kind_of(ds)


def read(path, kind, **options) -> xr.Dataset:
    """The dataset of ``kind`` in ``path``, loaded into memory and checked (:func:`check`).
    ``kind`` may be a tuple of kinds: the file must be one of them."""
    ds = _open(path)
    if isinstance(kind, tuple):
        found = kind_of(ds)
        kind = found if found in kind else kind[0]
    try:
        with ds:
            loaded = ds.load()
    except Exception as exc:   # a truncated file can open and fail on its data
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DatasetError(f"{path}: unreadable netCDF file ({msg})") from None
    return check(loaded, kind, source=str(path), **options)


def read_attrs(path, kind: str) -> dict:
    """The global attributes of the ``kind`` file ``path`` (its data not read; kind,
    variables and attributes checked, not values)."""
    ds = _open(path)
    with ds:
        mod = contract(kind)
        found = kind_of(ds)
        if found != kind:
            what = f"a {found} dataset" if found else "not a dataset of this study"
            raise DatasetError(f"{path}: expected a {kind} dataset, got {what}")
        missing = [a for a in mod.ATTRS if a not in ds.attrs]
        if missing:
            raise DatasetError(f"{path}: {kind} dataset lacks attributes {missing}")
        return dict(ds.attrs)
