"""scripts/evaluate_ego_motion on bags with known answers: radar/ego_twist
with chosen errors against /ground_truth/odom, the odometry's ATE against a
TUM ground truth, and bad input refused with one line."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
import rospy  # noqa: E402
from geometry_msgs.msg import TwistWithCovarianceStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402


def _script(src_dir):
    return os.path.join(src_dir, "scripts", "evaluate_ego_motion")


def _make(tmp_path, speed_err, yaw_err_deg, odo_offset, filtered=False):
    """Truth: 2 m/s, yaw rate 0.1 rad/s, 50 Hz; ego twists at 20 Hz with a constant
    speed error and an alternating (+/-) yaw-rate error; odometry = truth shifted in y."""
    t0 = 1700000000.0
    bag_path = str(tmp_path / "run.bag")
    tum = tmp_path / "gt.tum"
    with rosbag.Bag(bag_path, "w") as bag, open(tum, "w") as f:
        for i in range(501):
            t = t0 + 0.02 * i
            yaw = 0.1 * (t - t0)
            x = 20.0 * math.sin(yaw)  # radius 20 m: v / w
            y = 20.0 * (1 - math.cos(yaw))
            m = Odometry()
            m.header.stamp = rospy.Time.from_sec(t)
            m.twist.twist.linear.x = 2.0
            m.twist.twist.angular.z = 0.1
            m.pose.pose.position.x, m.pose.pose.position.y = x, y
            m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            bag.write("/ground_truth/odom", m, m.header.stamp)
            f.write("%.6f %.6f %.6f 0 0 0 %.9f %.9f\n" % (t, x, y, math.sin(yaw / 2), math.cos(yaw / 2)))
            o = Odometry()
            o.header.stamp = m.header.stamp
            o.pose = m.pose
            o.pose.pose.position.y = y + odo_offset
            o.twist.twist.linear.x = 2.0
            o.twist.twist.angular.z = 0.1
            bag.write("odometry", o, o.header.stamp)
            if i % 5 == 0:
                e = TwistWithCovarianceStamped()
                e.header.stamp = rospy.Time.from_sec(t + 0.01)
                e.twist.twist.linear.x = 2.0 + speed_err
                e.twist.twist.angular.z = 0.1 + math.radians(yaw_err_deg) * (1 if (i // 5) % 2 else -1)
                e.twist.covariance[0] = 0.01 ** 2
                e.twist.covariance[35] = 0.01 ** 2
                bag.write("radar/ego_twist", e, e.header.stamp)
                if filtered:  # a "filtered" series with half the errors
                    e.twist.twist.linear.x = 2.0 + 0.5 * speed_err
                    e.twist.twist.angular.z = 0.1 + 0.5 * math.radians(yaw_err_deg) * (1 if (i // 5) % 2 else -1)
                    bag.write("radar/ego_twist_filtered", e, e.header.stamp)
    return bag_path, str(tum)


def test_known_errors(tmp_path, src_dir):
    bag, tum = _make(tmp_path, speed_err=0.03, yaw_err_deg=0.5, odo_offset=0.2)
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, _script(src_dir), "--bag", bag, "--gt-tum", tum, "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    r = json.load(open(out))
    e = r["ego_motion"]
    assert e["estimates"] == 100  # the 101st lies after the last ground truth
    assert e["speed_rmse"] == pytest.approx(0.03, abs=1e-9)
    assert e["speed_mean_error"] == pytest.approx(0.03, abs=1e-9)
    assert e["yaw_rate_rmse_deg_s"] == pytest.approx(0.5, abs=1e-6)
    assert abs(e["yaw_rate_mean_error_deg_s"]) < 0.01
    # 0.5 deg/s = 0.0087 rad/s is within 2 sigma (0.02); 0.03 m/s is not.
    assert e["yaw_rate_within_2sigma"] == 1.0
    assert e["speed_within_2sigma"] == 0.0
    o = r["odometry"]
    assert o["ate_raw_rmse"] == pytest.approx(0.2, abs=1e-4)
    assert o["ate_aligned_rmse"] < 0.05
    assert o["speed_rmse"] == pytest.approx(0.0, abs=1e-9)
    assert "ego-motion: 100 cycles" in p.stdout
    assert "ego_motion_filtered" not in r and "filtered" not in p.stdout


def test_filtered_series_is_scored_beside_the_raw_one(tmp_path, src_dir):
    bag, _ = _make(tmp_path, speed_err=0.03, yaw_err_deg=0.5, odo_offset=0.0, filtered=True)
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, _script(src_dir), "--bag", bag, "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    r = json.load(open(out))
    assert r["ego_motion"]["speed_rmse"] == pytest.approx(0.03, abs=1e-9)
    f = r["ego_motion_filtered"]
    assert f["estimates"] == 100
    assert f["speed_rmse"] == pytest.approx(0.015, abs=1e-9)
    assert f["yaw_rate_rmse_deg_s"] == pytest.approx(0.25, abs=1e-6)
    assert "ego-motion filtered:" in p.stdout


def test_bad_input(tmp_path, src_dir):
    bag, _ = _make(tmp_path, 0.0, 0.0, 0.0)
    p = subprocess.run([sys.executable, _script(src_dir), "--bag", str(tmp_path / "missing.bag"), "--out",
                        str(tmp_path / "r.json")], capture_output=True, text=True)
    assert p.returncode == 1 and "missing.bag" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    # A bag without ground truth is named.
    empty = str(tmp_path / "empty.bag")
    with rosbag.Bag(empty, "w"):
        pass
    p = subprocess.run([sys.executable, _script(src_dir), "--bag", bag, "--gt-bag", empty, "--out",
                        str(tmp_path / "r.json")], capture_output=True, text=True)
    assert p.returncode == 1 and "empty.bag" in p.stderr and "/ground_truth/odom" in p.stderr
    p = subprocess.run([sys.executable, _script(src_dir), "--help"], capture_output=True, text=True)
    assert p.returncode == 0 and "radar/ego_twist" in p.stdout


def test_two_outputs_that_are_one_file_are_refused_before_any_is_written(tmp_path, src_dir):
    bag, tum = _make(tmp_path, 0.0, 0.0, 0.0)
    out = tmp_path / "r.json"
    for other in (str(out), "%s/./r.json" % tmp_path):
        p = subprocess.run([sys.executable, _script(src_dir), "--bag", bag, "--gt-tum", tum, "--odometry-tum", other,
                            "--out", str(out)], capture_output=True, text=True)
        assert p.returncode == 1, p.stdout + p.stderr
        assert "--odometry-tum %s: is also the --out output" % other in p.stderr, p.stderr
        assert len(p.stderr.strip().splitlines()) == 1 and not out.exists()
    # Two files: both written.
    p = subprocess.run([sys.executable, _script(src_dir), "--bag", bag, "--gt-tum", tum, "--odometry-tum",
                        str(tmp_path / "o.tum"), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert out.exists() and (tmp_path / "o.tum").read_text().count("\n") == 501
