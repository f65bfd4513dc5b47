"""Checkpoints of a preparation, so that a killed job resumes instead of starting over.

A preparation writes ``<out>.ckpt.nc`` at the end of each stage (RL: after the rain's own
dynamics; AV: after the steady flow, before the tilt) and, for GG, every
``gg_checkpoint_every`` drops. A rerun with the same config finds it and goes on from
there; the result is bit-identical to an uninterrupted run because stages restart from
an exactly restored state (``incline.dem.state``) and every later step is deterministic.
A checkpoint made with another config (``config_sha256``) is ignored; one that cannot be
read (truncated, corrupt) is deleted with one line in the log and the run starts afresh.
It is deleted once the layer file is written.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import xarray as xr

from ..dem.state import simulation_from_state, state_dataset
from ..io import config_sha256, read_netcdf, write_netcdf

log = logging.getLogger("incline.prepare")


class StopAfterStage(RuntimeError):
    """Raised by a checkpoint told to stop after a stage (tests of resumption)."""


class Checkpoint:
    def __init__(self, path, config: dict, stop_after: str | None = None, flow_store=None):
        self.path = Path(path)
        self.sha = config_sha256(config)
        self.stop_after = stop_after
        #: a :class:`.flow_store.FlowStore` (AV: the flow stage shared across angles) or None
        self.flow_store = flow_store

    def _read(self, stage):
        if not self.path.exists():
            return None
        try:
            ds = read_netcdf(self.path)
        except Exception as exc:   # truncated or corrupt (a job killed mid-write elsewhere)
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            log.warning("checkpoint %s is unreadable (%s): discarded, starting afresh",
                        self.path, msg)
            self.path.unlink()
            return None
        if ds.attrs.get("ckpt_config_sha256") != self.sha or ds.attrs.get("ckpt_stage") != stage:
            return None
        return ds

    def _write(self, ds, stage, info):
        ds.attrs.update(ckpt_stage=stage, ckpt_config_sha256=self.sha,
                        ckpt_info=json.dumps(info, sort_keys=True))
        write_netcdf(ds, self.path)
        if self.stop_after == stage:
            raise StopAfterStage(stage)

    def save_sim(self, stage, sim, info, arrays=None):
        ds = state_dataset(sim)
        for k, v in (arrays or {}).items():
            ds[f"ckpt_{k}"] = (tuple(f"ckpt_{k}_dim{i}" for i in range(np.ndim(v))), np.asarray(v))
        self._write(ds, stage, info)

    def load_sim(self, stage):
        ds = self._read(stage)
        if ds is None:
            return None
        arrays = {k[5:]: ds[k].values for k in ds.data_vars if k.startswith("ckpt_")}
        state = ds.drop_vars([k for k in ds.data_vars if k.startswith("ckpt_")])
        return simulation_from_state(state), json.loads(ds.attrs["ckpt_info"]), arrays

    def save_arrays(self, stage, arrays: dict, info):
        ds = xr.Dataset({k: (tuple(f"{k}_dim{i}" for i in range(np.ndim(v))), np.asarray(v))
                         for k, v in arrays.items()})
        self._write(ds, stage, info)

    def load_arrays(self, stage):
        ds = self._read(stage)
        if ds is None:
            return None
        return {k: ds[k].values for k in ds.data_vars}, json.loads(ds.attrs["ckpt_info"])

    def clear(self):
        if self.path.exists():
            self.path.unlink()
