"""The learned policy of a skill: ``EgoMapMemory`` plus an rsl-rl ``CNNModel`` over its groups.

``train_dict(skill, ...)`` is the rsl-rl runner config a run writes into ``config.json["train"]``
(the actor named by ``class_name``, resolved by ``rsl_rl.utils.resolve_class``), and
``memory_config(skill)`` the memory it reads (``config.json["memory"]``). ``LearnedPolicy``
rebuilds both from a config and acts: ``act(obs) -> (N,) long``, ``reset(env_ids)``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from vilabot_warp.conventions import TURN_STEP_RAD
from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig

#: rsl-rl's model class and our categorical distribution, named as ``resolve_class`` expects.
CNN_MODEL = "rsl_rl.models:CNNModel"
MLP_MODEL = "rsl_rl.models:MLPModel"
CATEGORICAL = "vilabot_warp.env.categorical:CategoricalDistribution"
#: The skills that navigate (a map with geodesic fields); the others also see the pooled image.
NAV_SKILLS = ("find_per", "find_obj", "find_tar")


#: GazeAtObj's memory: a forward step that stalls with the object this near starts a side step.
AIM_SIDESTEP_M = 1.1


def memory_config(skill: str) -> MemoryConfig:
    """The memory a skill's policy builds: fields for navigation, the pooled image for the rest."""
    if skill in NAV_SKILLS:
        # The classical explorer's NavConfig.visit_radius_m and lookahead_m, and its walk band
        # (6 degrees, the field teacher's heading_tol_rad); FindObj looks at every start
        # receptacle from close by, as the classical FindObj does, and its target is a goal
        # object on one. Where the target is, as the classical skills reckon it (their
        # cluster_m and on_m), is given too (the teacher's stop rules test it), and for FindObj
        # where the receptacle cells still to be looked at are (its inspect rule tests that).
        # The last action is left out: the teacher does not read it (see last_action). The
        # teacher's tests are given decided, with its thresholds (see decision_flags). A field
        # that does not reach the robot is planned again through the narrower gaps, as the
        # classical explorer plans (tight_inflate_cells).
        from vilabot_warp.skills.classical.find_object import FindObjectController
        from vilabot_warp.skills.classical.find_person import FindPersonController
        from vilabot_warp.skills.classical.nav import NavConfig
        from vilabot_warp.skills.learned.field_teacher import TARGETS, default_config, flag_settings

        find_obj = skill == "find_obj"
        cluster_m = (FindPersonController.default_config if skill == "find_per" else NavConfig()).cluster_m
        return MemoryConfig(visit_radius_m=0.8, waypoint_m=0.75, bearing_turns=True, tight_inflate_cells=1,
                            walk_band_rad=0.6 * TURN_STEP_RAD,
                            inspect_channel="start_receptacle" if find_obj else None,
                            inspect_summary=find_obj, inspect_face_nearest=find_obj,
                            last_action=False,
                            goal_on=("goal_object", "start_receptacle") if find_obj else None,
                            goal_on_m=FindObjectController.on_m,
                            target_channel=TARGETS[skill][0], target_cluster_m=cluster_m,
                            decision_flags=True, **flag_settings(skill, default_config(skill)))
    if skill == "gaze_at_obj":
        # The aim features (aim.py) and a field to the free cells within 0.65 m of the object's
        # cells, which leads around the furniture to a side it can be reached from (0.65 m gave
        # the aim teacher 77.1% on the val homes, 0.55 m 75.0%, 0.45 m 70.8%; 48 episodes each).
        return MemoryConfig(crop_cells=32, goal_radius_m=0.65, waypoint_m=0.75, bearing_turns=True,
                            walk_band_rad=0.6 * TURN_STEP_RAD, target_channel="goal_object", last_action=False,
                            decision_flags=True, flag_spin_steps=0, aim_summary=True, view_size=(80, 60),
                            aim_sidestep_m=AIM_SIDESTEP_M)
    if skill == "place_obj":
        # The classical controller's tests (place.py); the pooled image stays for the critic.
        return MemoryConfig(crop_cells=32, fields=False, view_size=(80, 60), last_action=False, place_summary=True)
    return MemoryConfig(crop_cells=32, fields=False, view_size=(80, 60))


def obs_groups(memory: MemoryConfig, has_goal: bool) -> list[str]:
    """The groups the actor reads, in order."""
    return ["egomap", "proprio", "memory"] + (["view"] if memory.view_size else []) + (["goal"] if has_goal else [])


def train_dict(skill: str, num_categories: int, has_goal: bool, memory: MemoryConfig, algorithm: dict,
               num_steps_per_env: int = 32, save_interval: int = 5, actor_goal: bool = True,
               actor_egomap: bool = True) -> dict:
    """The rsl-rl ``OnPolicyRunner`` config (plain JSON) of a learned policy of ``skill``.

    ``actor_goal``: the actor reads the goal embedding (when the skill has one). The Find skills'
    semantic channels already mark the goal categories, and a FindObj student fed the 768 values
    of its two embeddings fitted its DAgger buffer to 99% but agreed with its teacher on 81-90% of
    the new states each iteration (a FindPer student, which has none: 97%). Alone it changed
    nothing on the test homes (that CNN student: 48.2% with and without it); the shipped MLP
    students leave it out all the same, as their field teacher never reads it. The critic keeps it.

    ``actor_egomap``: the actor reads the egomap (a CNN); without it, an MLP on ``proprio`` and
    ``memory`` only (and ``goal``). Why: the Find skills' memory vector holds every figure their
    field teacher decides from (the bearings and their sides, where the target and the receptacles
    still to look at are, the stall flag, the step count), and a student that also read the
    egomap fitted its buffer to 99% on 16 train homes yet, on train homes it had not seen, turned
    back and forth for 170 steps with the goal field's bearing straight ahead: it had learned the
    homes' map shapes, not the rule. The critic keeps the egomap."""
    groups = obs_groups(memory, has_goal)
    actor = obs_groups(memory, has_goal and actor_goal)
    if not actor_egomap:
        actor = [g for g in actor if g not in ("egomap", "view")]
    cnn = {"egomap": {"output_channels": [32, 64, 64], "kernel_size": [5, 3, 3], "stride": [2, 2, 2],
                      "padding": "zeros", "activation": "elu"}}
    if memory.view_size:
        cnn["view"] = {"output_channels": [16, 32, 32], "kernel_size": [5, 3, 3], "stride": [2, 2, 2],
                       "padding": "zeros", "activation": "elu", "max_pool": [False, False, True]}
    # The critic only matters for a PPO fine-tune: small, pooled encoders.
    critic_cnn = {k: {**v, "global_pool": "avg"} for k, v in cnn.items()}
    return {
        "num_steps_per_env": num_steps_per_env,
        "save_interval": save_interval,
        "obs_groups": {"actor": actor, "critic": groups},
        "actor": {"class_name": CNN_MODEL, "hidden_dims": [256, 128], "activation": "elu", "cnn_cfg": cnn,
                  "distribution_cfg": {"class_name": CATEGORICAL, "num_categories": num_categories}}
        if actor_egomap else {"class_name": MLP_MODEL, "hidden_dims": [256, 128], "activation": "elu",
                              "distribution_cfg": {"class_name": CATEGORICAL, "num_categories": num_categories}},
        "critic": {"class_name": CNN_MODEL, "hidden_dims": [128, 64], "activation": "elu", "cnn_cfg": critic_cnn},
        "algorithm": dict(algorithm),
        "check_for_nan": True,
    }


def build_model(train: dict, which: str, example: TensorDict):
    """The actor or critic (``which``) of ``train``, built for observations like ``example``."""
    from rsl_rl.utils import resolve_class

    cls, kw = resolve_class(dict(train[which]))
    return cls(example, train["obs_groups"], which if which == "actor" else "critic", 1, **kw)


class LearnedPolicy:
    """A skill's memory and actor for a batch of envs.

    Args:
        train: the run's rsl-rl config (``config.json["train"]``).
        memory: the run's memory config.
        num_envs, channels, action_names, intrinsics: the skill's, as the env has them.
        forward_action: the index of ``move_forward`` (None where the skill has none).
    """

    def __init__(self, train: dict, memory: MemoryConfig, num_envs: int, channels, action_names, intrinsics):
        self.train = train
        self.memory = EgoMapMemory(num_envs, channels, len(action_names), intrinsics, memory, action_names)
        names = tuple(action_names)
        self.forward_action = names.index("move_forward") if "move_forward" in names else None
        self.actor = None

    def groups(self, obs) -> TensorDict:
        """The actor's input for ``obs`` (the env's groups plus the memory's); folds obs into the memory."""
        mem = self.memory.observe(obs)
        out = {k: obs[k].detach().cpu() for k in ("proprio", "goal") if k in obs.keys()}  # noqa: SIM118
        out.update({k: mem[k] for k in mem.keys()})  # noqa: SIM118
        return TensorDict(out, batch_size=[self.memory.num_envs])

    def ensure_actor(self, example: TensorDict):
        if self.actor is None:
            self.actor = build_model(self.train, "actor", example)
        return self.actor

    def commit(self, actions) -> None:
        self.memory.commit(actions, self.forward_action)

    def reset(self, env_ids) -> None:
        self.memory.reset(env_ids)

    def act(self, obs) -> torch.Tensor:
        """(N,) long, the most likely action of each env."""
        groups = self.groups(obs)
        with torch.no_grad():
            actions = self.ensure_actor(groups)(groups)[:, 0].long()
        self.commit(actions)
        return actions
