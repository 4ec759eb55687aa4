"""The learned skills' map memory: the look-ahead bearing and the struck-off frontier, on hand-made maps."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig, descent_point, distance_fields

INTR = CameraIntrinsics(width=8, height=6, hfov_deg=42.0, max_range_m=10.0)


def _euclid(shape, goal):
    rr, cc = np.mgrid[:shape[0], :shape[1]]
    return np.hypot(rr - goal[0], cc - goal[1]).astype(np.float32)


def test_descent_walks_the_given_length_toward_the_goal():
    field = _euclid((40, 40), (20, 35))
    assert descent_point(field, (20, 10), 7.5) == (20, 18)  # 8 straight steps: the first past 7.5
    assert descent_point(field, (20, 33), 7.5) == (20, 35)  # the goal comes first
    field[:, :] = np.inf
    assert descent_point(field, (20, 10), 7.5) is None  # unreachable
    assert descent_point(_euclid((40, 40), (5, 5)), (60, 60), 3) is None  # outside the window


@pytest.mark.parametrize("yaw, goal_xy, bearing", [
    (0.0, (0.0, 2.0), 90.0),  # the goal to the left of a robot facing +x
    (np.pi / 2, (0.0, 2.0), 0.0),  # ahead of one facing +y
    (np.pi / 2, (2.0, 0.0), -90.0),  # to its right
])
def test_waypoint_bearing_is_relative_to_the_base_heading(yaw, goal_xy, bearing):
    mem = EgoMapMemory(1, ("person",), 4, INTR, MemoryConfig(waypoint_m=0.75, field_window_cells=64))
    cell = mem.map.config.cell_m * mem.pool
    half, w = mem.map.half, 64
    mem.field_origin[0] = (half - w // 2 * mem.pool, half - w // 2 * mem.pool)  # the window centred on the start
    goal_rc = (np.array(goal_xy[::-1]) / cell + w // 2).astype(int)
    mem.raw_fields[0, 0] = _euclid((w, w), goal_rc) * cell
    rc = mem.map.world_to_cell(np.zeros((1, 2)))
    out = mem._waypoint_bearings(np.zeros((1, 2)), np.array([yaw]), rc).numpy()[0]
    got = np.rad2deg(np.arctan2(out[1], out[0]))
    assert out[2] == 1.0 and abs((got - bearing + 180) % 360 - 180) < 6.0, got
    assert out[3:].tolist() == [0.0, 0.0, 0.0]  # the person field reaches nothing
    mem.config = MemoryConfig(waypoint_m=0.75, field_window_cells=64, bearing_turns=True)
    turns = mem._waypoint_bearings(np.zeros((1, 2)), np.array([yaw]), rc).numpy()[0]
    assert turns.shape == (8,) and turns[3] == pytest.approx(np.clip(got / 10.0, -3, 3), abs=1e-4)
    assert turns[4:].tolist() == [0.0] * 4


def test_a_reached_frontier_is_struck_off():
    """Two frontier patches, the robot on the near one: once struck off the frontier field leads to
    the far one; without ``visit_radius_m`` it stays at the robot's feet."""
    obstacle = np.zeros((30, 30), bool)
    explored = np.ones((30, 30), bool)
    explored[15, 0] = explored[15, 29] = False  # unexplored cells at both ends of row 15
    cfg = MemoryConfig(inflate_cells=0)
    semantic = np.zeros((0, 30, 30), bool)
    plain = distance_fields(obstacle, explored, semantic, (15, 2), cfg, 0.1)[0]
    assert plain[15, 2] < 0.2
    visited = np.zeros((30, 30), bool)
    visited[:, :10] = True
    struck = distance_fields(obstacle, explored, semantic, (15, 2), cfg, 0.1, visited)[0]
    assert struck[15, 2] == pytest.approx(2.6, abs=0.05)  # to the frontier cells next to (15, 29)


def test_a_field_closed_at_full_clearance_is_planned_through_the_tight_gap():
    """A wall across a 30 x 30 map of 0.1 m cells with a 3-cell doorway (0.3 m), the person's cells
    beyond it: grown by 2 cells the doorway closes and the field does not reach the robot; with
    tight_inflate_cells 1 it opens to one cell, and the field at the robot is the path through it
    (checked against a breadth-first search on the tight free cells). The frontier field, which
    reaches the robot on its side, is planned at the full clearance and does not change."""
    obstacle = np.zeros((30, 30), bool)
    obstacle[15, :] = True
    obstacle[15, 14:17] = False  # the doorway, cells 14-16
    explored = np.ones((30, 30), bool)
    explored[2, 2] = False  # a frontier on the robot's side
    semantic = np.zeros((1, 30, 30), bool)
    semantic[0, 27, 25] = True  # the person, beyond the wall
    robot = (5, 5)
    full = distance_fields(obstacle, explored, semantic, robot, MemoryConfig(goal_radius_m=0.25), 0.1)
    tight = distance_fields(obstacle, explored, semantic, robot,
                            MemoryConfig(goal_radius_m=0.25, tight_inflate_cells=1), 0.1)
    assert not np.isfinite(full[1][robot]) and np.isfinite(tight[1][robot])
    np.testing.assert_array_equal(full[0], tight[0])
    # Brute force: 8-connected Dijkstra by hand on the cells outside the wall grown by one cell.
    from scipy import ndimage

    blocked = ndimage.binary_dilation(obstacle, ndimage.generate_binary_structure(2, 1), iterations=1)
    near = ndimage.distance_transform_edt(~semantic[0]) * 0.1 <= 0.25
    dist = np.full((30, 30), np.inf)
    frontier = [(0.0, tuple(rc)) for rc in np.argwhere(near & ~blocked)]
    import heapq

    heapq.heapify(frontier)
    while frontier:
        d, (r, c) = heapq.heappop(frontier)
        if d >= dist[r, c]:
            continue
        dist[r, c] = d
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < 30 and 0 <= cc < 30 and not blocked[rr, cc]:
                    heapq.heappush(frontier, (d + np.hypot(dr, dc), (rr, cc)))
    assert tight[1][robot] == pytest.approx(dist[robot] * 0.1, abs=1e-4)


def test_memory_strikes_off_where_it_stands_at_a_frontier():
    mem = EgoMapMemory(1, ("person",), 4, INTR, MemoryConfig(visit_radius_m=0.8))
    rc = mem.map.world_to_cell(np.zeros((1, 2)))
    w = mem.fields.shape[-1]
    mem.field_origin[0] = rc[0] - w // 2 * mem.pool
    mem.field_age[0] = 0
    mem.fields[0, 0] = 1.0
    at = (rc[0] - mem.field_origin[0]) // mem.pool
    mem.fields[0, 0, at[0], at[1]] = 0.0  # a frontier under the robot
    mem._strike_reached_frontier(np.zeros((1, 2)), rc)
    fine = mem.map.config.cell_m
    struck = np.argwhere(mem.visited[0]) - rc[0]
    assert np.hypot(*struck.T).max() * fine <= 0.8 + 1e-9 and len(struck) > 100
    assert mem.field_age[0] >= mem.config.field_every  # the fields are planned again at once
    mem.reset(torch.tensor([0]))
    assert not mem.visited.any()


def test_old_checkpoints_memory_is_unchanged_by_default():
    """A config without the new keys (the checkpoints trained before them) builds the old memory:
    no strike-off, no bearings, the same memory vector width."""
    old = MemoryConfig.from_dict({"crop_cells": 48})
    assert old.visit_radius_m == 0.0 and old.waypoint_m == 0.0 and old.inspect_channel is None
    assert not old.bearing_turns
    obs = {"image": torch.zeros(1, 2, INTR.height, INTR.width), "proprio": torch.zeros(1, 10)}
    obs["proprio"][0, 3] = 1.0  # cos(yaw): yaw 0
    for config, width in ((old, 4 + 3), (MemoryConfig(waypoint_m=0.75), 4 + 3 + 3 * 2),
                          (MemoryConfig(waypoint_m=0.75, bearing_turns=True), 4 + 3 + 4 * 2)):
        mem = EgoMapMemory(1, ("person",), 4, INTR, config)
        mem.reset([0])
        assert mem.observe(obs)["memory"].shape == (1, width)


def test_pending_receptacle_stand_cells_join_the_frontier_goals():
    """An explored room with no frontier: with a start receptacle not yet looked at, the frontier
    field leads to the free cells within inspect_stand_m of it; without one it reaches nothing."""
    obstacle = np.zeros((30, 30), bool)
    explored = np.ones((30, 30), bool)
    cfg = MemoryConfig(inflate_cells=0, inspect_channel="start_receptacle")
    semantic = np.zeros((1, 30, 30), bool)
    none = distance_fields(obstacle, explored, semantic, (15, 2), cfg, 0.1)[0]
    assert np.isinf(none).all()
    pending = np.zeros((30, 30), bool)
    pending[15, 25] = True
    field = distance_fields(obstacle, explored, semantic, (15, 2), cfg, 0.1, pending=pending)[0]
    assert field[15, 2] == pytest.approx((25 - 2) * 0.1 - 0.9, abs=0.06)  # to 0.9 m short of it


def test_looking_at_a_receptacle_marks_it_inspected():
    cfg = MemoryConfig(inspect_channel="start_receptacle")
    mem = EgoMapMemory(1, ("goal_object", "start_receptacle"), 4, INTR, cfg)
    sem = mem.map.semantic.numpy()
    near_ahead, near_behind, far_ahead = mem.map.world_to_cell(np.array([[1.0, 0.0], [-1.0, 0.0], [3.0, 0.0]]))
    for r, c in (near_ahead, near_behind, far_ahead):
        sem[0, 1, r, c] = 1
    mem.map.semantic.assign(sem)
    cells = mem.map.semantic.numpy()[:, 1] > 0
    mem._mark_inspected(cells, np.zeros((1, 2)), np.array([0.0]))  # the camera looks along +x
    assert mem.inspected[0][tuple(near_ahead)] and not mem.inspected[0][tuple(near_behind)]
    assert not mem.inspected[0][tuple(far_ahead)]  # past inspect_range_m
    assert mem.pending(0).sum() == 2
    mem.reset([0])
    assert not mem.inspected.any()
    sem = mem.map.semantic.numpy()
    sem[0, 1, near_behind[0], near_behind[1]] = 1
    mem.map.semantic.assign(sem)
    obs = {"image": torch.zeros(1, 3, INTR.height, INTR.width), "proprio": torch.zeros(1, 10)}
    obs["proprio"][0, 3] = 1.0
    egomap = mem.observe(obs)["egomap"]
    assert egomap.shape[1] == mem.num_layers == 3 + 2 + 1 + 3  # the pending layer before the fields
    assert egomap[0, 5].sum() > 0  # the receptacle cell behind, still to be looked at (within the crop)
    with pytest.raises(UserError, match="inspect_channel"):
        EgoMapMemory(1, ("person",), 4, INTR, cfg)


@pytest.mark.parametrize("goal_xy, side", [((2.0, 0.05), 0.0), ((2.0, 1.0), 1.0), ((2.0, -1.0), -1.0)])
def test_walk_band_gives_the_side_of_the_look_ahead_bearing(goal_xy, side):
    """Within ``walk_band_rad`` of ahead the side is 0 (walk), else +1 left / -1 right; an
    unreachable field gives 0 with its reached flag 0."""
    cfg = MemoryConfig(waypoint_m=0.75, field_window_cells=64, bearing_turns=True, walk_band_rad=np.deg2rad(6.0))
    mem = EgoMapMemory(1, ("person",), 4, INTR, cfg)
    assert mem.bearing_width == 5
    cell = mem.map.config.cell_m * mem.pool
    half, w = mem.map.half, 64
    mem.field_origin[0] = (half - w // 2 * mem.pool, half - w // 2 * mem.pool)
    goal_rc = (np.array(goal_xy[::-1]) / cell + w // 2).astype(int)
    mem.raw_fields[0, 0] = _euclid((w, w), goal_rc) * cell
    rc = mem.map.world_to_cell(np.zeros((1, 2)))
    out = mem._waypoint_bearings(np.zeros((1, 2)), np.array([0.0]), rc).numpy()[0].reshape(2, 5)
    got = np.rad2deg(np.arctan2(out[0, 1], out[0, 0]))
    assert out[0, 2] == 1.0 and out[0, 4] == side, (got, out[0])
    assert (abs(got) <= 6.0) == (side == 0.0)
    assert out[1].tolist() == [0.0] * 5  # the person field reaches nothing


def test_goal_on_keeps_only_goal_cells_on_the_support():
    """FindObj's goal field with ``goal_on``: a goal object on the start receptacle draws it, one
    lying elsewhere does not (without ``goal_on`` the nearer one, off the receptacle, wins)."""
    channels = ("goal_object", "start_receptacle")

    def goal_field_at_robot(config, with_support=True):
        mem = EgoMapMemory(1, channels, 4, INTR, config)
        g = mem.map.config.size_cells
        at = mem.map.world_to_cell
        sem = np.zeros((1, 2, g, g), bool)
        near_off, far_on = at(np.array([[1.5, 0.0], [-3.0, 0.0]]))
        sem[0, 0][tuple(near_off)] = sem[0, 0][tuple(far_on)] = True
        support = at(np.array([[-3.1, 0.0], [-3.2, 0.0]]))
        sem[0, 1][support[:, 0], support[:, 1]] = with_support
        rc = at(np.zeros((1, 2)))
        if not with_support:
            # And one at the field window's corner, where a distance transform of a mask with no
            # support cell reads 1 cell (its distances run from that corner).
            w = config.field_window_cells * mem.pool
            corner = np.clip(rc[0] - w // 2, 0, g - w)
            sem[0, 0][corner[0], corner[1]] = True
        mem._refresh_fields(np.zeros((1, g, g), np.uint8), np.ones((1, g, g), np.uint8), sem, rc)
        window = (rc[0] - mem.field_origin[0]) // mem.pool
        return float(mem.raw_fields[0, 1, window[0], window[1]])

    plain = dict(inflate_cells=0, goal_radius_m=0.5)
    assert goal_field_at_robot(MemoryConfig(**plain)) == pytest.approx(1.5 - 0.5, abs=0.15)
    on = goal_field_at_robot(MemoryConfig(**plain, goal_on=channels, goal_on_m=0.3))
    assert on == pytest.approx(3.0 - 0.5, abs=0.15)
    # No support cell mapped: no goal object counts, the field reaches nothing.
    assert np.isinf(goal_field_at_robot(MemoryConfig(**plain, goal_on=channels, goal_on_m=0.3), with_support=False))
    with pytest.raises(UserError, match="goal_on"):
        EgoMapMemory(1, ("person",), 4, INTR, MemoryConfig(goal_on=channels))


def test_new_memory_keys_round_trip_and_default_off():
    cfg = MemoryConfig(walk_band_rad=0.1, goal_on=("goal_object", "start_receptacle"))
    import json

    assert MemoryConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    old = MemoryConfig.from_dict({"crop_cells": 48})
    assert old.walk_band_rad == 0.0 and old.goal_on is None


def test_target_features_say_where_the_mapped_target_is():
    """A person's cells 1 m ahead and 0.5 m to the left: seen, 1.12 m, 26.6 degrees (2.66 turns,
    left of the walk band); FindObj's goal object counts only on a start receptacle."""
    cfg = MemoryConfig(waypoint_m=0.75, walk_band_rad=np.deg2rad(6.0), target_channel="person", target_cluster_m=0.9)
    mem = EgoMapMemory(1, ("person",), 4, INTR, cfg)
    rc0 = mem.map.world_to_cell(np.zeros((1, 2)))
    assert mem._target_features(np.zeros((1, 2)), np.array([0.0]), rc0).numpy().tolist() == [[0.0] * 8]
    sem = mem.map.semantic.numpy()
    r, c = mem.map.world_to_cell(np.array([[1.0, 0.5]]))[0]
    sem[0, 0, r, c] = 1
    mem.map.semantic.assign(sem)
    centre = mem.map.cell_to_world(np.array([[r, c]]))[0]
    out = mem._target_features(np.zeros((1, 2)), np.array([0.0]), rc0).numpy()[0]
    b = np.arctan2(centre[1], centre[0])
    assert out[0] == 1.0 and out[1] == pytest.approx(np.hypot(*centre), abs=1e-5) and out[2] == out[1]
    assert out[3:6] == pytest.approx([np.cos(b), np.sin(b), b / np.deg2rad(10.0)], abs=1e-5)
    assert out[6] == 1.0 and out[7] == 1.0  # left of the band; the field (not planned) reads unreachable
    facing = mem._target_features(np.zeros((1, 2)), np.array([b]), rc0).numpy()[0]
    assert facing[6] == 0.0 and facing[5] == pytest.approx(0.0, abs=1e-5)

    obj = MemoryConfig(waypoint_m=0.75, target_channel="goal_object", goal_on=("goal_object", "start_receptacle"))
    mem = EgoMapMemory(1, ("goal_object", "start_receptacle"), 4, INTR, obj)
    sem = mem.map.semantic.numpy()
    sem[0, 0, r, c] = 1  # an object with no receptacle under it
    mem.map.semantic.assign(sem)
    assert mem.target_summary(0, np.zeros(2)) is None
    sem[0, 1, r, c + 1] = 1
    mem.map.semantic.assign(sem)
    assert mem.target_summary(0, np.zeros(2))[0] == pytest.approx(np.hypot(*centre), abs=1e-5)
    with pytest.raises(UserError, match="target_channel"):
        EgoMapMemory(1, ("person",), 4, INTR, MemoryConfig(target_channel="person"))


def test_goal_on_target_matches_the_whole_map_distance_transform():
    """``target_summary`` transforms only around the goal cells; on random maps it keeps exactly
    the goal cells that the whole-map transform keeps (brute-force reference)."""
    from scipy import ndimage

    cfg = MemoryConfig(waypoint_m=0.75, target_channel="goal_object", goal_on=("goal_object", "start_receptacle"))
    mem = EgoMapMemory(1, ("goal_object", "start_receptacle"), 4, INTR, cfg)
    g, fine = mem.map.config.size_cells, mem.map.config.cell_m
    rng = np.random.default_rng(3)
    xy = np.array([0.3, -0.2])
    for _ in range(20):
        sem = np.zeros_like(mem.map.semantic.numpy())
        centre = rng.integers(20, g - 20, 2)
        for ch, count in ((0, 6), (1, 12)):
            pts = np.clip(centre + rng.integers(-15, 16, (count, 2)), 0, g - 1)
            sem[0, ch, pts[:, 0], pts[:, 1]] = 1
        mem.map.semantic.assign(sem)
        goal, support = sem[0, 0] > 0, sem[0, 1] > 0
        kept = goal & (ndimage.distance_transform_edt(~support) * fine <= cfg.goal_on_m)
        got = mem.target_summary(0, xy)
        if not kept.any():
            assert got is None
            continue
        pts = mem.map.cell_to_world(np.argwhere(kept))
        d = np.linalg.norm(pts - xy, axis=1)
        assert got[0] == pytest.approx(d.min()) and got[1] == pytest.approx(pts[d <= d.min() + cfg.target_cluster_m].mean(0))


def test_pending_features_say_where_the_receptacle_still_to_look_at_is():
    """Two receptacle cells 1.0 m and 1.2 m ahead-left, not looked at: seen, the nearer's distance,
    the centre of both (within inspect_cluster_m), its bearing; a third 2 m beyond that is not in
    the centre; looked-at cells are not pending; the features are the summary's."""
    cfg = MemoryConfig(waypoint_m=0.75, walk_band_rad=np.deg2rad(6.0), inspect_channel="start_receptacle",
                       inspect_summary=True)
    mem = EgoMapMemory(1, ("goal_object", "start_receptacle"), 4, INTR, cfg)
    xy = np.zeros((1, 2))
    assert mem.pending_summary(0, xy[0]) is None
    assert mem._pending_features(xy, np.array([0.0])).numpy().tolist() == [[0.0] * 7]
    cells = mem.map.world_to_cell(np.array([[1.0, 0.3], [1.2, 0.3], [3.2, 0.3]]))
    sem = mem.map.semantic.numpy()
    sem[0, 1, cells[:, 0], cells[:, 1]] = 1
    mem.map.semantic.assign(sem)
    pts = mem.map.cell_to_world(cells)
    near, centre = mem.pending_summary(0, xy[0])
    assert near == pytest.approx(np.hypot(*pts[0]), abs=1e-6)
    assert centre == pytest.approx(pts[:2].mean(axis=0), abs=1e-6)
    out = mem._pending_features(xy, np.array([0.0])).numpy()[0]
    b = np.arctan2(centre[1], centre[0])
    assert out[:3] == pytest.approx([1.0, near, np.hypot(*centre)], abs=1e-5)
    assert out[3:7] == pytest.approx([np.cos(b), np.sin(b), b / np.deg2rad(10.0), 1.0], abs=1e-5)
    mem.inspected[0, cells[0, 0], cells[0, 1]] = True  # the nearest looked at: the next one leads
    near2, _ = mem.pending_summary(0, xy[0])
    assert near2 == pytest.approx(np.hypot(*pts[1]), abs=1e-6)
    with pytest.raises(UserError, match="inspect_channel"):
        EgoMapMemory(1, ("goal_object",), 4, INTR, MemoryConfig(inspect_summary=True))


def test_facing_the_nearest_pending_cell_marks_it():
    """The val-home loop: receptacle cells 1.0-1.2 m ahead whose nearest lies 19 degrees left and
    the others ahead. Their centre lies within the 12-degree face tolerance, yet the nearest cell
    is outside the 16.8-degree view that marks a cell looked at, so facing the centre never marks
    it. With inspect_face_nearest the point to face is that cell: not faced from here, and once
    the camera turns 10 degrees left it is within the tolerance and looking marks it."""
    base = dict(waypoint_m=0.75, walk_band_rad=np.deg2rad(6.0), inspect_channel="start_receptacle",
                inspect_summary=True)
    xy = np.zeros((1, 2))
    for nearest in (False, True):
        mem = EgoMapMemory(1, ("goal_object", "start_receptacle"), 4, INTR,
                           MemoryConfig(**base, inspect_face_nearest=nearest))
        cells = mem.map.world_to_cell(np.array([[0.95, 0.33], [1.1, 0.05], [1.15, -0.05], [1.2, -0.1]]))
        sem = mem.map.semantic.numpy()
        sem[0, 1, cells[:, 0], cells[:, 1]] = 1
        mem.map.semantic.assign(sem)
        pts = mem.map.cell_to_world(cells)
        first = np.degrees(np.arctan2(pts[0, 1], pts[0, 0]))
        assert 16.8 < first < 12.0 + 10.0  # outside the marking view, inside it after one turn
        _, point = mem.pending_summary(0, xy[0])
        bearing = np.degrees(np.arctan2(point[1], point[0]))
        if not nearest:
            assert abs(bearing) <= 12.0  # "faced" ...
            mem._mark_inspected(mem.map.semantic.numpy()[:, 1] > 0, xy, np.array([0.0]))
            assert not mem.inspected[0][tuple(cells[0])]  # ... and the nearest stays pending
        else:
            assert point == pytest.approx(pts[0], abs=1e-9) and bearing > 12.0  # turn toward it
            cam = np.deg2rad(10.0)
            assert abs(bearing - 10.0) <= 12.0
            mem._mark_inspected(mem.map.semantic.numpy()[:, 1] > 0, xy, np.array([cam]))
            assert mem.inspected[0][tuple(cells[0])]
    from vilabot_warp.skills.learned.policy import memory_config

    assert memory_config("find_obj").inspect_face_nearest and not MemoryConfig().inspect_face_nearest


def test_find_obj_memory_has_the_pending_features():
    from vilabot_warp.skills.learned.policy import memory_config

    assert memory_config("find_obj").inspect_summary and not memory_config("find_per").inspect_summary
    assert not MemoryConfig().inspect_summary  # off for the checkpoints trained before it


def test_without_last_action_the_one_hot_stays_zero_and_the_stall_flag_stays():
    """``last_action=False``: the vector keeps its width, its one-hot is zeros, the step count and
    the stalled flag (a forward step that did not move) are still there."""
    from tensordict import TensorDict

    def observe(mem):
        image = torch.zeros(1, 1 + len(mem.channels), INTR.height, INTR.width)
        image[:, 0] = 5.0  # nothing near
        proprio = torch.tensor([[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]])
        return mem.observe(TensorDict({"image": image, "proprio": proprio}, batch_size=[1]))["memory"][0]

    on = EgoMapMemory(1, (), 4, INTR, MemoryConfig(fields=False))
    off = EgoMapMemory(1, (), 4, INTR, MemoryConfig(fields=False, last_action=False))
    for mem in (on, off):
        observe(mem)
        mem.commit(torch.tensor([1]), forward_action=1)  # a forward step that goes nowhere
    a, b = observe(on), observe(off)
    assert a.shape == b.shape == (4 + 3,)
    assert a[:5].tolist() == [0, 1, 0, 0, 0] and b[:5].tolist() == [0, 0, 0, 0, 0]
    assert a[5:].tolist() == b[5:].tolist() and b[6] == 1.0  # steps / max_steps, stalled
    from vilabot_warp.skills.learned.policy import memory_config

    assert not memory_config("find_per").last_action and memory_config("pick_obj").last_action
