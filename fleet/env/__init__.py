"""Multi-agent environments on the engine (docs/env.md).

``glider_fleet_v0``: the PettingZoo environment (parallel and AEC), one
agent per controlled vehicle. :class:`BatchedFleetEnv`: many episodes in one
engine batch, arrays in and out, for fast training loops.
"""

from fleet.env import glider_fleet_v0
from fleet.env.batched import BatchedFleetEnv

__all__ = ["BatchedFleetEnv", "glider_fleet_v0"]
