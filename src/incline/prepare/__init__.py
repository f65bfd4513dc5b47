"""Preparation protocols GG, RL, AV and the unjamming angle alpha_c."""
from .api import prepare_layer, prepare_to_file
from .settings import PREPS, PrepareConfig

__all__ = ["prepare_layer", "prepare_to_file", "PrepareConfig", "PREPS"]
