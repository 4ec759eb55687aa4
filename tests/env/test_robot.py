"""The kinematic base and arm on hand-made grids: exact step sizes, no wall passing, sliding, FK."""

import math

import numpy as np
import torch

from vilabot_warp.conventions import FORWARD_STEP_M, TURN_STEP_RAD
from vilabot_warp.robot import arm
from vilabot_warp.robot.base import GridBatch, forward_delta, move_base, turn, wrap_angle
from vilabot_warp.skills.base import facing


def open_grid(h=100, w=100, wall_col=None):
    free = np.ones((1, h, w), bool)
    free[:, [0, -1], :] = False
    free[:, :, [0, -1]] = False
    if wall_col is not None:
        free[:, :, wall_col:] = False
    return GridBatch(free=torch.from_numpy(free), origin_w=torch.zeros(1, 2), cell_m=0.05)


def test_forward_is_exactly_a_quarter_metre_along_the_heading():
    g = open_grid()
    yaw = torch.tensor([0.0, math.pi / 2, 0.3])
    xy = torch.full((3, 2), 2.5)
    new, hit = move_base(g, torch.zeros(3, dtype=torch.long), xy, forward_delta(yaw))
    assert not hit.any()
    d = new - xy
    assert torch.allclose(torch.linalg.norm(d, dim=-1), torch.full((3,), FORWARD_STEP_M), atol=1e-6)
    assert torch.allclose(torch.atan2(d[:, 1], d[:, 0]), yaw, atol=1e-5)


def test_turns_are_ten_degrees_and_wrap():
    yaw = torch.tensor([math.pi - 0.01, 0.0])
    out = turn(yaw, torch.tensor([1, -1]))
    assert abs(out[1].item() + TURN_STEP_RAD) < 1e-6
    assert -math.pi <= out[0].item() < math.pi
    assert abs(wrap_angle(out[0] - (math.pi - 0.01 + TURN_STEP_RAD)).item()) < 1e-6


def test_driving_into_a_wall_stops_at_the_wall_and_counts_a_collision():
    g = open_grid(wall_col=60)  # x >= 3.0 m is blocked
    xy = torch.tensor([[2.5, 2.5]])
    yaw = torch.zeros(1)
    hits = 0
    for _ in range(10):
        xy, hit = move_base(g, torch.zeros(1, dtype=torch.long), xy, forward_delta(yaw))
        hits += int(hit.item())
        assert bool(g.is_free(torch.zeros(1, dtype=torch.long), xy).item())
        assert xy[0, 0].item() < 3.0
    assert xy[0, 0].item() > 3.0 - 0.05 - 1e-6  # got within one cell of the wall
    assert hits >= 8


def test_a_diagonal_move_into_a_wall_slides_along_it():
    g = open_grid(wall_col=60)
    xy = torch.tensor([[2.95, 2.5]])
    new, hit = move_base(g, torch.zeros(1, dtype=torch.long), xy, forward_delta(torch.tensor([math.pi / 4])))
    assert hit.item()
    assert new[0, 1].item() > 2.5 + 0.15  # slid in +y
    assert new[0, 0].item() < 3.0


def test_gripper_forward_kinematics():
    g = arm.gripper_point_w(torch.tensor([[1.0, 2.0]]), torch.tensor([math.pi / 2]), torch.tensor([0.9]),
                            torch.tensor([arm.ARM_EXTENSION_MAX_M]))
    assert torch.allclose(g, torch.tensor([[1.0, 2.0 + arm.ARM_REACH_M, 0.9]]), atol=1e-6)
    assert abs(arm.ARM_REACH_M - 0.8) < 1e-9
    p, t, lift, ext = arm.clamp_joints(torch.tensor(9.0), torch.tensor(-9.0), torch.tensor(5.0), torch.tensor(-1.0))
    got = [p.item(), t.item(), lift.item(), ext.item()]
    assert np.allclose(got, [arm.HEAD_PAN_MAX, arm.HEAD_TILT_MIN, arm.LIFT_MAX_M, 0.0], atol=1e-6)


def test_facing_is_half_the_hfov_about_the_camera_heading():
    half = math.radians(21.0)
    base = torch.zeros(3, 2)
    yaw = torch.zeros(3)
    pts = torch.tensor([[[1.0, math.tan(math.radians(20))]], [[1.0, math.tan(math.radians(22))]], [[-1.0, 0.0]]])
    assert facing(base, yaw, pts, half)[:, 0].tolist() == [True, False, False]


def test_part_boxes_are_the_boxes_of_an_instances_separate_pieces():
    """A person of two disjoint pieces (a torso and a forearm held out): two boxes, each its
    piece's exactly, and the gap between them (inside the one bounding box) is in neither."""
    import dataclasses

    from vilabot_warp.env.scene_index import part_boxes
    from vilabot_warp.sensors.box_scene import Box, box_scene

    scene = box_scene([Box("person", (0.0, 0.0, 0.0), (0.3, 0.4, 1.7)), Box("person", (0.5, 0.1, 1.0), (0.9, 0.2, 1.1))])
    one = dataclasses.replace(scene, face_instance=np.ones_like(scene.face_instance))
    boxes = part_boxes(one, 1)
    boxes = boxes[np.argsort(boxes[:, 0, 0])]
    np.testing.assert_allclose(boxes[0], [[0.0, 0.0, 0.0], [0.3, 0.4, 1.7]], atol=1e-6)
    np.testing.assert_allclose(boxes[1], [[0.5, 0.1, 1.0], [0.9, 0.2, 1.1]], atol=1e-6)
    gap = np.array([0.4, 0.15, 1.05])
    assert not ((gap >= boxes[:, 0]) & (gap <= boxes[:, 1])).all(axis=1).any()
    assert part_boxes(one, 7).shape == (0, 2, 3)
