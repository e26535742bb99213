"""The ego-motion options of the command-line tools, tried as an adversary
would: each bad combination is refused with one line naming the option, and
no output file is left behind."""
import os

import pytest


def test_candump_to_bag_refuses_bad_ego_options(run, src_dir, tmp_path):
    log = os.path.join(src_dir, "test", "data", "sample.candump")
    out = tmp_path / "out.bag"
    cases = [
        (["--fuse-radar-velocity"], "--fuse-radar-velocity needs --ego-motion"),
        (["--no-wheel-speed"], "--no-wheel-speed and --no-gyro go with --fuse-radar-velocity"),
        (["--ego-motion", "--no-gyro"], "--no-wheel-speed and --no-gyro go with --fuse-radar-velocity"),
        (["--nonholonomic-x", "0"], "--nonholonomic-x goes with --ego-motion"),
        (["--ego-motion", "--nonholonomic-x", "abc"], "--nonholonomic-x needs a number"),
        (["--ego-motion", "--nonholonomic-x", "nan"], "nonholonomic_x: nan is outside"),
        (["--ego-filter"], "--ego-filter goes with --ego-motion"),
        (["--ego-motion", "--set", "ego.stamp=median"], "ego.stamp"),
    ]
    for args, reason in cases:
        p = run("candump_to_bag", *args, log, out, check=False)
        assert p.returncode == 1, args
        assert reason in p.stderr, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert not out.exists(), args


def test_candump_to_bag_writes_ego_twist(run, src_dir, tmp_path):
    log = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.candump.gz")
    if not os.path.exists(log):
        pytest.skip("bundled lap not present")
    out = tmp_path / "lap.bag"
    p = run("candump_to_bag", "--no-detections", "--ego-motion", "--fuse-radar-velocity", "--no-wheel-speed",
            "--ego-filter", log, out)
    assert "radar/ego_twist:" in p.stdout and "odometry fused" in p.stdout
    rosbag = pytest.importorskip("rosbag")
    with rosbag.Bag(str(out)) as b:
        info = b.get_type_and_topic_info().topics
        clouds = info["radar/points"].message_count
        twists = info["radar/ego_twist"].message_count
        assert info["radar/ego_twist"].msg_type == "geometry_msgs/TwistWithCovarianceStamped"
        assert twists >= 0.99 * clouds, (twists, clouds)
        # The temporal filter: one filtered twist per estimate, at its stamp, with a smaller variance.
        assert info["radar/ego_twist_filtered"].message_count == twists
        raw = list(b.read_messages(topics=["radar/ego_twist"]))
        flt = list(b.read_messages(topics=["radar/ego_twist_filtered"]))
        assert [m.header.stamp for _, m, _ in raw] == [m.header.stamp for _, m, _ in flt]
        later = range(len(raw) // 2, len(raw))
        assert sum(flt[i][1].twist.covariance[35] < raw[i][1].twist.covariance[35] for i in later) >= 0.99 * len(later)
        speeds = [m.twist.twist.linear.x for _, m, _ in b.read_messages(topics=["radar/ego_twist"])]
    # The bundled lap drives at 2.5 m/s most of the time.
    assert sorted(speeds)[len(speeds) // 2] == pytest.approx(2.5, abs=0.05)


def test_radar_slam_offline_refuses_bad_doppler_settings(run, tmp_path):
    for kv, reason in [("doppler.enabled=maybe", "is not true or false"),
                       ("doppler.max_residual=abc", "is not a number"),
                       ("doppler.foo=1", "unknown key")]:
        p = run("radar_slam_offline", "--bag", tmp_path / "none.bag", "--out", tmp_path / "o", "--set", kv, check=False)
        assert p.returncode == 1 and reason in p.stderr and "doppler." in p.stderr, (kv, p.stderr)


def test_radar_ego_motion_help(run):
    p = run("radar_ego_motion", "--help")
    assert "radar/ego_twist" in p.stdout and "~inlier_threshold" in p.stdout and "~nonholonomic_x" in p.stdout
