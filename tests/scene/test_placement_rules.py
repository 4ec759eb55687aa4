"""Placement rules are catalogue data, and the generator's stages honour them (and only them)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vilabot_warp.conventions import rng_for
from vilabot_warp.scene import placement_rules
from vilabot_warp.scene.catalog import (
    ACTIVITY_POSTURE,
    FURNITURE_BY_NAME,
    RECEPTACLE_BY_NAME,
    RECEPTACLES,
    ROOM_BY_NAME,
)
from vilabot_warp.scene.generation.floor_plan import plan_floor
from vilabot_warp.scene.generation.furnishing import MeshCache, furnish, furniture_spec
from vilabot_warp.scene.generation.layout import HomeConfig
from vilabot_warp.scene.generation.rects import rotate_xy
from vilabot_warp.scene.generator import generate_layout
from vilabot_warp.scene.placement_rules import (
    ACTIVITY_RULES,
    FURNITURE_RULES,
    SEATS,
    FurnitureRule,
    Near,
)

CATALOGUED = set(RECEPTACLE_BY_NAME) | set(FURNITURE_BY_NAME)


def test_rules_name_catalogue_pieces_and_activities():
    for rule in FURNITURE_RULES:
        assert rule.name in CATALOGUED
        assert rule.carries is None or rule.carries in FURNITURE_BY_NAME
        if rule.chairs is not None:
            assert RECEPTACLE_BY_NAME[rule.name].shape == "table" and 1 <= rule.chairs[0] <= rule.chairs[1]
        if rule.near is not None:
            assert rule.near.anchor in CATALOGUED and rule.near.how in ("faces", "in_front", "beside")
            spec = furniture_spec(rule.name)
            if rule.near.how == "faces":  # the wall in front of a piece that stands against one
                assert spec.against_wall and furniture_spec(rule.near.anchor).against_wall
            if rule.near.how == "in_front":
                assert not spec.against_wall
    assert placement_rules.TABLE_CHAIR in RECEPTACLE_BY_NAME
    assert set(SEATS) == {r.name for r in RECEPTACLES if r.shape == "seat"}
    assert {r.activity for r in ACTIVITY_RULES} == set(ACTIVITY_POSTURE)
    for rule in ACTIVITY_RULES:
        assert set(rule.at) <= set(RECEPTACLE_BY_NAME) and set(rule.not_in) <= set(ROOM_BY_NAME)
        if ACTIVITY_POSTURE[rule.activity] == "sitting":
            assert rule.at and set(rule.at) <= set(SEATS)
    for room in ROOM_BY_NAME.values():
        assert set(room.activities) <= set(ACTIVITY_POSTURE)
    for kinds in (placement_rules.BASE_ROOMS, placement_rules.EXTRA_ROOMS, placement_rules.START_ROOMS):
        assert set(kinds) <= set(ROOM_BY_NAME)


def _furnished_homes(n: int = 30):
    """Stages 1-2 only (floor plan, furniture) of ``n`` seeded homes: [(plan, furnished)]."""
    cfg, out = HomeConfig(), []
    for k in range(n):
        rng = rng_for(0, f"rules_{k}", 0)
        plan = plan_floor(cfg, rng)
        furnished = furnish(plan, cfg, rng, MeshCache()) if plan is not None else None
        if furnished is not None:
            out.append((plan, furnished))
    assert len(out) >= n // 2
    return out


def _honoured(piece, anchor, near: Near) -> bool:
    """Does ``piece`` stand where ``near`` puts it relative to ``anchor``?"""
    fx, fy = rotate_xy(0.0, -1.0, anchor.yaw)  # the anchor's front
    dx, dy = piece.x - anchor.x, piece.y - anchor.y
    if near.how == "faces":
        return abs(abs(piece.yaw - anchor.yaw) - np.pi) < 1e-6 and fx * dx + fy * dy > 0
    if near.how == "in_front":
        ahead = fx * dx + fy * dy
        return piece.yaw == anchor.yaw and abs(fx * dy - fy * dx) < 1e-2 and ahead > anchor.spec.size[1] / 2
    # "beside": next to the anchor's footprint along its width, gap_m apart, backs flush.
    side, back = rotate_xy(dx, dy, -anchor.yaw)
    (al, ah), (pl, ph) = anchor.mesh_local.bounds[:, :2], piece.mesh_local.bounds[:, :2]
    beside = min(abs(side - (ah[0] + near.gap_m - pl[0])), abs(side - (al[0] - near.gap_m - ph[0])))
    return piece.yaw == anchor.yaw and beside < 2e-3 and abs(back - (ah[1] - ph[1])) < 2e-3


def _rates(homes, rules) -> dict[str, tuple[int, int]]:
    """name -> (pieces placed as their rule says, pieces whose anchor is in the room)."""
    rates = {}
    for _plan, furnished in homes:
        for rule in rules:
            for it in furnished.items:
                anchors = [a for a in furnished.items if a.room == it.room and a.spec.name == rule.near.anchor]
                if it.spec.name == rule.name and anchors:
                    ok, total = rates.get(rule.name, (0, 0))
                    rates[rule.name] = (ok + _honoured(it, anchors[0], rule.near), total + 1)
    return rates


def test_near_rules_are_honoured():
    # A rule's spot is tried first and a piece falls back to its usual way when it does not fit
    # there, so most (not all) pieces follow it; placed at random, hardly any would.
    rules = [r for r in FURNITURE_RULES if r.near is not None]
    rates = _rates(_furnished_homes(), rules)
    assert set(rates) == {r.name for r in rules}
    for name, (ok, total) in rates.items():
        assert total >= 10 and ok / total >= 0.6, (name, ok, total)


def test_a_rule_added_to_the_data_is_honoured(monkeypatch):
    homes = _furnished_homes()
    rule = FurnitureRule("plant", near=Near("couch", "beside", gap_m=0.1))
    ok, total = _rates(homes, [rule])["plant"]
    assert ok <= 0.2 * total  # without the rule, a plant seldom stands right beside the couch
    monkeypatch.setitem(placement_rules.FURNITURE_RULE_BY_NAME, "plant", rule)
    ok, total = _rates(_furnished_homes(), [rule])["plant"]
    assert total >= 5 and ok / total >= 0.6, (ok, total)


@pytest.mark.parametrize("name", ["train_000", "test_004"])
def test_carried_pieces_come_with_their_host(name):
    layout = generate_layout(name, 0)
    prims = [i.prim for i in layout.instances]
    for rule in (r for r in FURNITURE_RULES if r.carries is not None):
        hosts = [p for p in prims if re.fullmatch(rf"{rule.name}_\d+", p.rsplit("/", 1)[-1])]
        carried = [p for p in prims if re.fullmatch(rf"{rule.carries}_\d+", p.rsplit("/", 1)[-1])]
        assert hosts and len(carried) == len(hosts)
        for host in hosts:  # written right after its host, in the same room, with its number
            k = host.rsplit("_", 1)[-1]
            assert prims[prims.index(host) + 1] == f"{host.rsplit('/', 1)[0]}/{rule.carries}_{k}"
