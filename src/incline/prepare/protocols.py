"""The registry of preparation protocols: ``PROTOCOLS[prep](cfg, rng, ckpt)``.

Each protocol builds a layer of cfg.n_grains grains on a rough substrate inclined at
cfg.alpha (simulation frame and reduced units of docs/conventions.md) and returns
``(sim, outcome, info, layer_vars)``: the final Simulation; ``"static"`` (the static
criterion met and the release check passed, :mod:`.settle`) or ``"flowing"``; the
protocol's own figures (written as ``info_*`` attributes); extra Layer variables
``{name: (dim, values, attrs)}``. ``ckpt`` (or None) is a :class:`.checkpoint.Checkpoint`.

RL: :mod:`.rain`; AV: :mod:`.avalanche`; GG: :mod:`.grain_by_grain`; the settings:
:mod:`.settings`; the box and substrate: :mod:`.box`.
"""
from .avalanche import prepare_av
from .grain_by_grain import prepare_gg
from .rain import prepare_rl
from .settings import PREPS, PrepareConfig  # noqa: F401  (imported from here by the workflow)

PROTOCOLS = {"GG": prepare_gg, "RL": prepare_rl, "AV": prepare_av}
