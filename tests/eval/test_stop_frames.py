"""The look-again threshold of ``--seg pred``: its rule, and that each Find skill gets its own."""

import numpy as np
import pytest

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.eval.skill_eval import PRED_MIN_LABEL_SHARE, PRED_VERIFY_STOP_PX, make_policy
from vilabot_warp.eval.stop_frames import verify_threshold
from vilabot_warp.skills import make_env


def test_the_threshold_is_a_tenth_of_the_fewest_pixels_a_right_stop_shows():
    rows = [{"success": True, "target_px": 3180}, {"success": True, "target_px": 9000},
            {"success": False, "target_px": 12},  # a wrong stop says nothing of a right one
            {"success": True, "target_px": 0}]  # nor does a right stop made on the map alone
    assert verify_threshold(rows) == 318
    assert verify_threshold([{"success": True, "target_px": 5}]) == 1
    with pytest.raises(ValueError):
        verify_threshold([{"success": False, "target_px": 500}])


@pytest.mark.parametrize("skill", sorted(PRED_VERIFY_STOP_PX))
def test_each_find_skill_looks_again_with_its_own_threshold_only_with_pred(skill):
    """With pred only, each Find skill looks again with its own threshold and keeps only the cells
    enough of whose views labelled them where ``PRED_MIN_LABEL_SHARE`` names it (its map then counts
    labels)."""
    world = build_world(EnvConfig(num_envs=1, scenes=("box_home",)))

    def floor(rgb, depth):
        return np.full(depth.shape, world.caster.class_names.index("floor"), np.int64)

    for seg, expected in (("gt", 0), ("pred", PRED_VERIFY_STOP_PX[skill])):
        env = make_env(EnvConfig(num_envs=1, scenes=("box_home",), skill=skill, segmentation=seg), world=world,
                       segmenter=floor if seg == "pred" else None)
        act, _ = make_policy("heuristic", env)
        ctrl = act.__self__
        assert ctrl.config.verify_stop_px == expected
        share = PRED_MIN_LABEL_SHARE.get(skill, 0.0) if seg == "pred" else 0.0
        assert ctrl.config.min_label_share == share and ctrl.map.config.count_labels == (share > 0)
