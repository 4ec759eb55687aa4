"""``perception.twins``: pickable classes of the same primitive and size, on made-up specs and the catalogue."""

from __future__ import annotations

from types import SimpleNamespace

from vilabot_warp.perception.twins import shape_twins


def _spec(name, shape, size):
    return SimpleNamespace(name=name, shape=shape, size=size)


def test_twins_need_the_same_primitive_and_a_close_size_on_every_axis():
    specs = [_spec("a", "sphere", (0.08, 0.08, 0.08)), _spec("b", "sphere", (0.09, 0.08, 0.08)),
             _spec("c", "box", (0.08, 0.08, 0.08)), _spec("d", "sphere", (0.08, 0.08, 0.30))]
    assert shape_twins(specs, own_shapes={}) == {"a": ["b"], "b": ["a"]}  # c: another primitive; d: too tall
    assert shape_twins(specs, rel_tol=0.0, abs_tol_m=0.0, own_shapes={}) == {}


def test_a_class_with_a_shape_of_its_own_is_nobodys_twin():
    specs = [_spec("a", "sphere", (0.08, 0.08, 0.08)), _spec("b", "sphere", (0.09, 0.08, 0.08))]
    assert shape_twins(specs, own_shapes={"a": None}) == {}


def test_the_catalogues_primitive_twins_are_the_classes_without_a_shape_of_their_own():
    """Apple and orange were the same sphere; the apple has its own shape now (stem, flattened)."""
    from vilabot_warp.scene.meshes.objects import SHAPES

    assert "orange" in shape_twins(own_shapes={})["apple"]
    twins = shape_twins()
    assert "apple" not in twins and not set(twins) & set(SHAPES)
    assert all(a in twins[b] for a, others in twins.items() for b in others)  # symmetric
