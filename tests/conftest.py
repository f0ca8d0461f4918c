"""Shared test set-up.

Unit tests of the pure cores import the packages straight from src/ (no build
needed); integration tests use the installed workspace that `scripts/emobot test`
builds and sources, and each gets a DDS domain of its own (see `ros_env`).
"""
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _pkg in sorted(os.listdir(os.path.join(ROOT, 'src'))):
    _path = os.path.join(ROOT, 'src', _pkg)
    if os.path.isdir(_path) and _path not in sys.path:
        sys.path.insert(0, _path)
sys.path.insert(0, os.path.join(ROOT, 'tests'))

from emobot_bringup.domains import DomainLease  # noqa: E402


@pytest.fixture
def ros_env(tmp_path):
    """Environment for child processes: this host only, a DDS domain of its own."""
    with DomainLease() as domain_id:
        env = dict(os.environ)
        env['ROS_DOMAIN_ID'] = str(domain_id)
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        env['ROS_LOG_DIR'] = str(tmp_path / 'ros_log')
        env['PYTHONUNBUFFERED'] = '1'
        yield env


def pytest_collection_modifyitems(items):
    """Every test that starts ROS processes (it takes `ros_env`) is `slow` (more in pytest.ini)."""
    for item in items:
        if 'ros_env' in getattr(item, 'fixturenames', ()):
            item.add_marker(pytest.mark.slow)
