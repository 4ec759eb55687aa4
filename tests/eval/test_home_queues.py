"""``HomeQueues``: the per-home episode queues the composed run's envs (and workers) take from."""

import dataclasses
import multiprocessing as mp

import pytest

from vilabot_warp.eval.composed_runner import HomeQueues


@dataclasses.dataclass(frozen=True)
class _Ep:  # only ``home`` matters to the queues
    home: int
    episode: int


def _episodes(counts):
    return [_Ep(h, e) for h, n in enumerate(counts) for e in range(n)]


def test_a_home_gives_its_own_episodes_in_order_then_the_home_with_the_most_left():
    q = HomeQueues(_episodes([2, 3, 4]), 3)
    assert [q.take(0), q.take(0)] == [_Ep(0, 0), _Ep(0, 1)]
    assert q.take(0) == _Ep(2, 0)  # home 0 is empty: home 2 has the most left (4)
    assert q.take(0) == _Ep(1, 0)  # homes 1 and 2 tie at 3: the lower index
    assert q.take(1) == _Ep(1, 1)  # a home with episodes left gives its own


def test_every_episode_is_taken_once_and_none_after():
    eps = _episodes([1, 4, 0, 2])
    q = HomeQueues(eps, 4)
    taken = [q.take(h % 4) for h in range(len(eps))]
    assert sorted(taken, key=lambda e: (e.home, e.episode)) == eps
    assert q.take(0) is None and q.take(2) is None


def test_queues_sharing_cursors_split_the_episodes_without_repeats():
    """Two consumers (as two worker processes would) over one shared cursor array: each episode is
    taken by exactly one of them, and per home they leave in their given order."""
    eps = _episodes([5, 2, 7])
    cursors = mp.get_context("spawn").Array("q", 3)
    a, b = HomeQueues(eps, 3, cursors), HomeQueues(eps, 3, cursors)
    taken = []  # (consumer, episode) in the order of the takes
    for k in range(20):
        for name, q, home in (("a", a, k % 3), ("b", b, (k + 1) % 3)):
            ep = q.take(home)
            if ep is not None:
                taken.append((name, ep))
    assert {name for name, _ in taken} == {"a", "b"}
    assert sorted((ep for _, ep in taken), key=lambda e: (e.home, e.episode)) == eps  # each once
    for h in range(3):
        assert [ep.episode for _, ep in taken if ep.home == h] == list(range([5, 2, 7][h]))
    assert a.take(0) is None and b.take(2) is None


def test_a_cursor_array_of_the_wrong_size_is_refused():
    with pytest.raises(ValueError, match="2 shared cursors for 3 homes"):
        HomeQueues(_episodes([1, 1, 1]), 3, mp.get_context("spawn").Array("q", 2))
