"""A store of AV flow stages shared by the layers that differ only in their angle.

An AV layer's flow stage (:func:`.avalanche.av_flow`: the rain at ``av_flow_alpha`` and its
flow until steady) reads neither the target angle ``alpha`` nor the fields that act only
after the tilt (:data:`NOT_READ_BY_FLOW`), and its random numbers come from ``seed`` alone.
So the AV layers of one seed at the angles of a study, or of the rounds of an alpha_c scan,
start from one and the same flowed state, today computed once per layer. With a store
(``incline prepare --av-flow-store DIR``) it is computed once and read back by the others:
every layer is bit for bit the layer computed without the store (the flowed state is
restored exactly, as a checkpoint is: :mod:`.checkpoint`), only cheaper.

A stored stage is a checkpoint file ``DIR/av_flow_<key>.nc`` whose key is the SHA-256 of
the layer's config without :data:`NOT_READ_BY_FLOW` and of the source of ``incline.dem``
and ``incline.prepare`` (a stage made by other code is never reused). The first job that
needs a stage computes and writes it while holding an exclusive lock on
``DIR/av_flow_<key>.lock`` (``fcntl.flock``, released by the system if the job dies); a job
of the same key waits for the lock, then reads it. Where the file system refuses locks,
each job computes the stage itself (the files are written atomically and equal).
"""
from __future__ import annotations

import contextlib
import logging
from pathlib import Path

from ..io import config_sha256, source_hash
from .checkpoint import Checkpoint

log = logging.getLogger("incline.prepare")

#: PrepareConfig fields the AV flow stage does not read (the tilt and what follows it):
#: tests/test_prepare_flow_store.py changes each and checks that the flow is the same.
NOT_READ_BY_FLOW = ("alpha", "max_time", "flow_detect", "av_arrest", "av_quench_gamma",
                    "av_quench_time")
STAGE = "av_flowed"


class FlowStore:
    """The stored flow stage of one layer config (module docstring)."""

    def __init__(self, directory, config: dict):
        key = {k: v for k, v in config.items() if k not in NOT_READ_BY_FLOW}
        key["_source"] = source_hash("incline.dem", "incline.prepare")
        self.sha = config_sha256(key)
        self.dir = Path(directory)
        self.path = self.dir / f"av_flow_{self.sha[:24]}.nc"
        self._store = Checkpoint(self.path, key)

    @contextlib.contextmanager
    def locked(self):
        """Hold the store's lock for this key (or nothing, where locks are refused)."""
        self.dir.mkdir(parents=True, exist_ok=True)
        lock = self.path.with_suffix(".lock")
        with open(lock, "a") as fh:
            try:
                import fcntl
                fcntl.flock(fh, fcntl.LOCK_EX)
            except (ImportError, OSError) as exc:
                log.warning("AV flow store %s: no lock (%s); computing the stage if absent",
                            lock, exc)
            yield   # the lock goes with the file's closing

    def load(self):
        """(Simulation, info, arrays) of the stored stage, or None."""
        got = self._store.load_sim(STAGE)
        if got is not None:
            log.info("AV flow stage read from the store: %s", self.path)
        return got

    def save(self, sim, info, arrays):
        self._store.save_sim(STAGE, sim, info, arrays)
        log.info("AV flow stage written to the store: %s", self.path)
