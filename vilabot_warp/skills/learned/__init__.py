"""Learned skill policies that build their own memory: an egocentric crop of the robot's own map.

``memory.EgoMapMemory`` folds each observation (depth, segmentation, pose) into a batched
semantic map (``skills.classical.semantic_map``, the classical skills' Warp kernels) and hands a
policy an egocentric crop of it, plus the last action and the step count; ``memory.MemoryConfig``
says which layers. The policy itself is rsl-rl's ``CNNModel`` over those groups, so rsl-rl's
runners and ``eval.checkpoints.load_policy`` build it by ``class_name`` as they build any model;
``wrapper.MemoryVecEnv`` adds the groups to a ``VecEnv``'s observations for rsl-rl's runners.
"""
