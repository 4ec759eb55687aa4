"""Gymnasium ids for the six skills: ``import vilabot_warp.gym``, then ``gymnasium.make(id, ...)``.

    import gymnasium, vilabot_warp.gym
    env = gymnasium.make("vilabot/FindPer-v0", scenes=("box_home",))
    # or, with no import of ours: gymnasium.make("vilabot_warp.gym:vilabot/FindPer-v0", ...)

Ids (``GYM_IDS``): ``vilabot/FindPer-v0``, ``vilabot/FindObj-v0``, ``vilabot/GazeAtObj-v0``,
``vilabot/PickObj-v0``, ``vilabot/FindTar-v0``, ``vilabot/PlaceObj-v0``. Each names
``vilabot_warp.skills.gym_env:HomeGymEnv`` as a string with its ``skill``; keyword arguments of
``gymnasium.make`` are ``EnvConfig`` fields (or ``cfg=EnvConfig(...)``), passed through.

Importing this module registers the ids, as Gymnasium's convention is (``import ale_py`` does
the same; Gymnasium 1.x has no plugin entry points any more): that is all it does, a dict
entry per id. Nothing is built, and neither torch nor the env is imported, until ``make``.
"""

from __future__ import annotations

ENTRY_POINT = "vilabot_warp.skills.gym_env:HomeGymEnv"
#: Gymnasium id -> skill name (``vilabot_warp.skills.registry.SKILLS``).
GYM_IDS = {
    "vilabot/FindPer-v0": "find_per",
    "vilabot/FindObj-v0": "find_obj",
    "vilabot/GazeAtObj-v0": "gaze_at_obj",
    "vilabot/PickObj-v0": "pick_obj",
    "vilabot/FindTar-v0": "find_tar",
    "vilabot/PlaceObj-v0": "place_obj",
}


def register_envs() -> None:
    """Register every id (again: idempotent)."""
    import gymnasium

    for env_id, skill in GYM_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=ENTRY_POINT, kwargs={"skill": skill})


register_envs()
