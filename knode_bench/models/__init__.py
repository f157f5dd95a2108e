"""Dynamics models: one object, three views (numpy/torch xdot, CasADi function)."""

from knode_bench.models.base import DynamicsModel
from knode_bench.models.physical import NominalModel, OracleModel, TranslationalModel

__all__ = ["DynamicsModel", "NominalModel", "OracleModel", "TranslationalModel"]
