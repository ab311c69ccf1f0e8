"""Shared test fixtures.

ROS isolation (see shared CONVENTIONS): every test that starts ROS gets its own ``ROS_DOMAIN_ID``
and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, so parallel runs never cross-talk.

Property tests (hypothesis) run derandomized by default, so ``make test`` and CI see the same
examples every run; ``HYPOTHESIS_PROFILE=explore make test PYTEST_ARGS=tests/robust`` searches
anew (what it finds goes in as an ``@example``).
"""

from __future__ import annotations

import os
import random

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

from marsupial.ros_env import isolated_ros_env, release_domain


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch):
    """An environment dict with a private, reserved ROS domain; also applied to this test process."""
    env = isolated_ros_env(seed=random.SystemRandom().randrange(1 << 30))
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION", "ROS_LOCALHOST_ONLY"):
        if key in env:
            monkeypatch.setenv(key, env[key])
        else:
            monkeypatch.delenv(key, raising=False)
    yield env
    release_domain(env["ROS_DOMAIN_ID"])
