"""Fixtures for the sim tests: a fresh headless PyBullet client per test."""

from __future__ import annotations

import pytest


@pytest.fixture
def client():
    """A DIRECT (headless) BulletClient, disconnected after the test."""
    import pybullet
    from pybullet_utils import bullet_client

    c = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    yield c
    try:
        c.disconnect()
    except Exception:  # noqa: BLE001  (already closed by the test)
        pass
