"""The six skills: one file per skill task (observation channels, episodes, success test), the
registry that names them and builds envs for them, and the classical controllers
(``skills.classical``) that run them without learning."""

from vilabot_warp.skills.registry import SKILLS, make_env, make_skill

__all__ = ["SKILLS", "make_env", "make_skill"]
