"""Prepare one layer: run a protocol and return (or write) its Layer dataset."""
from __future__ import annotations

import dataclasses
import logging
import time as _time

from pathlib import Path

import numpy as np

from .checkpoint import Checkpoint
from .flow_store import FlowStore
from ..dem.state import layer_dataset
from ..io import write_netcdf
from .measure import layer_measures
from .protocols import PROTOCOLS
from .settings import PrepareConfig

log = logging.getLogger("incline.prepare")


def config_dict(cfg: PrepareConfig) -> dict:
    """The fields of ``cfg``, but rolling_friction where it is 0 (off: the attributes and the
    config hash of a layer are those of the model without rolling resistance)."""
    return {k: v for k, v in dataclasses.asdict(cfg).items()
            if not (k == "rolling_friction" and v == 0)}


def prepare_layer(cfg: PrepareConfig, checkpoint=None):
    """Run the protocol of ``cfg`` (validated first) and return the Layer dataset.

    Attributes added to the Layer dataset: the measured h, phi_bulk, phi_layer, Z_bulk,
    outcome, every PrepareConfig field (prefixed ``prep_``), the protocol's own figures
    (``info_*``: e.g. AV flow travel in system lengths), the simulated time and wall time.
    Variables added: the protocol's own (GG: ``gg_drop_x``, ``gg_drop_y``, each drop's place).
    """
    cfg.validate()
    rng = np.random.default_rng(cfg.seed)
    t0 = _time.perf_counter()
    sim, outcome, info, layer_vars = PROTOCOLS[cfg.prep](cfg, rng, checkpoint)
    wall = _time.perf_counter() - t0
    c = sim.contacts()
    meas = layer_measures(sim.x, sim.y, sim.radius, sim.fixed, sim.L, c["i"], c["j"])
    extra = {f"prep_{k}": v for k, v in config_dict(cfg).items()}
    extra.update({f"info_{k}": float(v) for k, v in info.items()})
    extra.update(phi_bulk=meas["phi_bulk"], phi_layer=meas["phi_layer"], Z_bulk=meas["Z_bulk"],
                 sim_time=float(sim.time), wall_time=float(wall), n_grains=int(cfg.n_grains))
    ds = layer_dataset(sim, prep=cfg.prep, seed=cfg.seed, outcome=outcome, **extra)
    for name, var in layer_vars.items():
        ds[name] = var
    log.info("%s alpha=%g seed=%d: %s, h=%.2f phi_bulk=%.3f Z_bulk=%.2f, %.1f s wall",
             cfg.prep, cfg.alpha, cfg.seed, outcome, ds.attrs["h"], meas["phi_bulk"],
             meas["Z_bulk"], wall)
    return ds


def prepare_to_file(cfg: PrepareConfig, out, config=None, stop_after=None, av_flow_store=None):
    """Prepare and write the layer; resumes from ``<out>.ckpt.nc`` if a killed run left one
    (see :mod:`.checkpoint`). wall_time is an attribute, never a data variable.
    ``av_flow_store``: a directory where AV layers share their flow stage with the layers of
    other angles (:mod:`.flow_store`; the same layer, computed once); ignored by GG and RL."""
    cfgd = config_dict(cfg)
    out = Path(out)
    store = FlowStore(av_flow_store, cfgd) if (av_flow_store and cfg.prep == "AV") else None
    ckpt = Checkpoint(out.with_name(out.name + ".ckpt.nc"), cfgd, stop_after=stop_after,
                      flow_store=store)
    ds = prepare_layer(cfg, checkpoint=ckpt)
    path = write_netcdf(ds, out, config=config or cfgd, prep=cfg.prep,
                        alpha=float(cfg.alpha), seed=int(cfg.seed))
    ckpt.clear()
    return path
