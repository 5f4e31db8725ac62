"""Gymnasium environments of the robot (docs/envs.md; the stepping is docs/model.md §17).

Importing this module registers ``robodolphin/Swim-v0`` (joint torques; ``action="cpg"`` for the
CPG's drive) and ``robodolphin/SwimCPG-v0`` (the same with ``action="cpg"``) with Gymnasium (``import robodolphin``
alone does not import Gymnasium)::

    import gymnasium
    import robodolphin.envs
    env = gymnasium.make("robodolphin/Swim-v0")                          # one robot
    envs = gymnasium.make_vec("robodolphin/Swim-v0", num_envs=8, vectorization_mode="vector_entry_point")

Needs the ``envs`` extra (``pip install robodolphin[envs]``: Gymnasium).
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as e:  # pragma: no cover - the extra is part of the test installation
    raise ImportError("robodolphin.envs needs Gymnasium: pip install 'robodolphin[envs]'") from e

from .swim import ACTIONS, CPG_OFFSETS, SwimConfig, SwimEnv
from .vector import SwimVectorEnv

ENV_ID = "robodolphin/Swim-v0"
CPG_ENV_ID = "robodolphin/SwimCPG-v0"

for _id, _kwargs in ((ENV_ID, {}), (CPG_ENV_ID, {"action": "cpg"})):
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point="robodolphin.envs.swim:SwimEnv",
            vector_entry_point="robodolphin.envs.vector:SwimVectorEnv",
            kwargs=_kwargs,
        )

__all__ = ["ACTIONS", "CPG_ENV_ID", "CPG_OFFSETS", "ENV_ID", "SwimConfig", "SwimEnv", "SwimVectorEnv"]
