"""Shared fixtures: the dataset splits and one offline planner (the sentence model loads once
per test session, about 9 s)."""

import os

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")


@pytest.fixture(scope="session")
def train_records():
    from vilabot_warp.planner.dataset_builder import load_split

    return load_split("train")


@pytest.fixture(scope="session")
def test_records():
    from vilabot_warp.planner.dataset_builder import load_split

    return load_split("test")


@pytest.fixture(scope="session")
def planner(train_records):
    from vilabot_warp.planner.offline import OfflinePlanner

    return OfflinePlanner(train_records)
