"""Shared fixtures: where the built executables and the package sources are.

The CMake test registration passes RADAR_SLAM_BIN (devel/lib/radar_slam) and
RADAR_SLAM_SRC (the package root) in the environment.
"""
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def bin_dir():
    d = os.environ.get("RADAR_SLAM_BIN")
    if not d or not os.path.isdir(d):
        pytest.fail("RADAR_SLAM_BIN must point at devel/lib/radar_slam (run through catkin_make run_tests)")
    return d


@pytest.fixture(scope="session")
def src_dir():
    return os.environ.get("RADAR_SLAM_SRC", os.path.dirname(os.path.dirname(os.path.dirname(__file__))))


@pytest.fixture(scope="session")
def run(bin_dir):
    def _run(name, *args, check=True, **kw):
        return subprocess.run([os.path.join(bin_dir, name)] + [str(a) for a in args],
                              check=check, capture_output=True, text=True, **kw)
    return _run
