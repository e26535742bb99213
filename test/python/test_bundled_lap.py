"""The bundled lap (bags/garage_cars1_reflectors_low, one garage lap on the
documented 72 ms bus) through candump_to_bag and radar_slam_offline with the
shipped configuration: the loop closes at the lap's end and every SLAM pose
stays within the end-to-end replay test's bound of the ground truth.

The lap is the hard case for the loop closer: it returns to its start once,
at its very end, with the drift of the whole lap (about 1.3 m and 4 degrees
here). The second candidate submap, matched from the graph's pose, falls into
another minimum, so the closure lacks its second support and the lap ends
before a later node finds it; CRadarERD's second look (lc_second_look) matches
that submap again from the pose the first candidate implies. Without it, this
lap's closure is refused by support and the trajectory is off by more than the
bound (the cause of the replay test's failure when the bus became 72 ms).
"""
import bisect
import math
import os
import re

import pytest

BOUND = 0.5  # m, as test/launch/replay_e2e_*.test


def _tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                v = [float(x) for x in line.split()]
                rows.append((v[0], v[1], v[2]))
    return rows


def _worst_error(est, gt):
    times = [g[0] for g in gt]
    worst = 0.0
    for t, x, y in est:
        i = bisect.bisect_left(times, t)
        best = min((abs(times[j] - t), j) for j in (i - 1, i) if 0 <= j < len(gt))[1]
        assert abs(times[best] - t) < 0.02, "no ground truth near %.3f" % t
        worst = max(worst, math.hypot(x - gt[best][1], y - gt[best][2]))
    return worst


@pytest.fixture(scope="module")
def lap(run, src_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("lap")
    bag = d / "lap.bag"
    run("candump_to_bag", os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.candump.gz"), bag)
    return bag


def _slam(run, bag, out, *extra):
    run("radar_slam_offline", "--bag", bag, "--out", out, *extra)
    with open(os.path.join(out, "decisions.log")) as f:
        erd = [l for l in f if l.startswith("CRadarERD node")]
    return erd, _tum(os.path.join(out, "trajectory.tum"))


def test_the_bundled_lap_closes_its_loop_on_a_second_look(run, src_dir, lap, tmp_path):
    gt = _tum(os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.gt.tum"))
    erd, est = _slam(run, lap, tmp_path / "on")
    assert len(est) > 600
    accepted = [l for l in erd if l.rstrip().endswith("accepted")]
    assert any("(second look)" in l for l in accepted), "no closure confirmed by a second look"
    # Once closed, the later nodes' candidates agree from the graph's pose.
    assert any("(second look)" not in l for l in accepted)
    assert _worst_error(est, gt) < BOUND


def test_without_the_second_look_the_closure_lacks_support(run, src_dir, lap, tmp_path):
    ini = tmp_path / "graphslam.ini"
    with open(os.path.join(src_dir, "config", "graphslam.ini")) as f:
        text = f.read()
    assert re.search(r"^lc_second_look = true$", text, re.M)
    ini.write_text(re.sub(r"^lc_second_look = true$", "lc_second_look = false", text, flags=re.M))
    gt = _tum(os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.gt.tum"))
    erd, est = _slam(run, lap, tmp_path / "off", "--set", "slam.ini_file=%s" % ini)
    assert not any("(second look)" in l for l in erd)
    assert not any(l.rstrip().endswith("accepted") for l in erd)
    assert any("rejected by support" in l for l in erd)
    assert _worst_error(est, gt) > BOUND
