"""scripts/carmen_to_bag, scripts/relation_error and radar_slam_offline on
LaserScan bags: synthetic CARMEN logs with known answers, bad input, and the
real Radish logs of test/data/radish/ (short cuts) through the shipped
configuration."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

SRC = os.environ.get("RADAR_SLAM_SRC", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(SRC, "scripts", "lib"))
import relations as rel  # noqa: E402

CARMEN = os.path.join(SRC, "scripts", "carmen_to_bag")
RELERR = os.path.join(SRC, "scripts", "relation_error")
RADISH = os.path.join(SRC, "test", "data", "radish")


def tool(path, *args, check=True):
    return subprocess.run(["/usr/bin/python3", path] + [str(a) for a in args], capture_output=True, text=True,
                          check=check)


def write_log(path, poses, n=180, ranges=None, params=(), stamps=None):
    with open(path, "w") as f:
        f.write("# message formats defined: PARAM SYNC ODOM FLASER\n")
        for k, v in params:
            f.write("PARAM %s %s nohost 0\n" % (k, v))
        for i, (x, y, a) in enumerate(poses):
            r = ranges(i) if ranges else [5.0] * n
            t = stamps[i] if stamps else 10.0 + i
            f.write("FLASER %d %s %f %f %f %f %f %f %f pippo %f\n"
                    % (n, " ".join("%g" % v for v in r), x, y, a, x, y, a, t, t))


def read_bag(path):
    out = {}
    with rosbag.Bag(str(path)) as b:
        for topic, m, _ in b.read_messages():
            out.setdefault(topic, []).append(m)
    return out


def read_tum(path):
    a = np.loadtxt(str(path))
    return a[:, 0], rel.poses_of(a[:, 1:4], a[:, 4:8])


def odom_poses(msgs):
    return np.array([[m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y,
                      2 * math.atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w)] for m in msgs])


# --------------------------------------------------------------- carmen_to_bag

def test_help():
    for t in (CARMEN, RELERR):
        p = tool(t, "--help")
        assert p.returncode == 0 and "usage" in p.stdout
    assert "deg/sqrt(m)" in tool(CARMEN, "--help").stdout


def test_scan_fields_and_reference(tmp_path):
    # A robot starting at (3, 4) heading 90 deg, driving along +y; readings:
    # beam 0 is 0 (invalid), beam 1 is 30 (the laser's maximum: no return).
    poses = [(3.0, 4.0 + i, math.pi / 2 + 0.01 * i) for i in range(6)]
    rr = lambda i: [0.0, 30.0] + [2.0 + 0.01 * k for k in range(178)]
    write_log(tmp_path / "a.log", poses, ranges=rr, params=[("robot_front_laser_max", "30")])
    p = tool(CARMEN, tmp_path / "a.log", tmp_path / "a.bag", "--scale", 0, "--yaw-noise", 0, "--trans-noise", 0)
    assert "6 scans" in p.stdout
    b = read_bag(tmp_path / "a.bag")
    scans = b["scan"]
    assert len(scans) == 6
    s = scans[0]
    assert s.header.frame_id == "laser"
    assert s.angle_min == pytest.approx(-math.pi / 2)
    assert s.angle_increment == pytest.approx(math.radians(1.0))
    assert s.angle_max == pytest.approx(math.radians(89.0))
    assert s.range_max == pytest.approx(30.0)
    assert math.isnan(s.ranges[0]) and math.isinf(s.ranges[1]) and s.ranges[1] > 0
    assert s.ranges[2] == pytest.approx(2.0) and s.ranges[179] == pytest.approx(2.0 + 0.01 * 177, abs=1e-6)
    assert [m.header.stamp.to_sec() for m in scans] == pytest.approx([10.0 + i for i in range(6)])
    st = b["/tf_static"][0].transforms[0]
    assert (st.header.frame_id, st.child_frame_id) == ("base_link", "laser")
    # the reference: poses relative to the first (1 m steps straight ahead)
    t, ref = read_tum(tmp_path / "a.gt.tum")
    assert t == pytest.approx([10.0 + i for i in range(6)])
    for i in range(6):
        assert ref[i, 0] == pytest.approx(i * math.cos(0.005 * i), abs=0.02) and ref[i, 2] == pytest.approx(0.01 * i)
    # noise-free odometry is the reference at every scan time
    od = odom_poses(b["odometry"])
    for ti, r in zip(t, ref):
        k = int(np.argmin(abs(od[:, 0] - ti)))
        # (the reference file has 6 decimals)
        assert od[k, 0] == pytest.approx(ti) and od[k, 1:3] == pytest.approx(r[:2], abs=2e-6)
        assert od[k, 3] == pytest.approx(r[2], abs=2e-6)
    assert len(b["/tf"]) == len(b["odometry"])
    info = json.load(open(tmp_path / "a.json"))
    assert info["range_max_from"] == "PARAM robot_front_laser_max" and info["beams_invalid"] == 6


def test_361_beams_and_synthesised_time(tmp_path):
    poses = [(0.5 * i, 0.0, 0.0) for i in range(4)]
    write_log(tmp_path / "c.log", poses, n=361, stamps=[1.13486e9] * 4)
    p = tool(CARMEN, tmp_path / "c.log", tmp_path / "c.bag", "--speed", 0.25)
    assert "synthesised" in p.stderr
    s = read_bag(tmp_path / "c.bag")["scan"]
    assert s[0].angle_increment == pytest.approx(math.radians(0.5)) and s[0].angle_max == pytest.approx(math.pi / 2)
    assert s[0].range_max == pytest.approx(5.0)  # the largest reading; all readings equal it: no returns
    assert all(math.isinf(r) for r in s[0].ranges)
    dt = np.diff([m.header.stamp.to_sec() for m in s])
    assert dt == pytest.approx([2.0, 2.0, 2.0])  # 0.5 m at 0.25 m/s


def test_noise_model(tmp_path):
    # 400 m straight: scale error and yaw random walk as stated.
    poses = [(4.0 * i, 0.0, 0.0) for i in range(101)]
    write_log(tmp_path / "s.log", poses, n=180)
    tool(CARMEN, tmp_path / "s.log", tmp_path / "s.bag", "--scale", 5, "--yaw-noise", 0, "--trans-noise", 0)
    od = odom_poses(read_bag(tmp_path / "s.bag")["odometry"])
    assert od[-1, 1] == pytest.approx(400.0 * 1.05, rel=1e-9) and abs(od[-1, 3]) < 1e-12
    tool(CARMEN, tmp_path / "s.log", tmp_path / "y.bag", "--scale", 0, "--yaw-noise", 1.0, "--trans-noise", 0,
         "--seed", 7)
    b = read_bag(tmp_path / "y.bag")["odometry"]
    od = odom_poses(b)
    dyaw = np.diff(np.unwrap(od[:, 3]))
    ds = np.hypot(np.diff(od[:, 1]), np.diff(od[:, 2]))
    assert np.all(ds == pytest.approx(0.1, abs=1e-6))
    # 4000 steps of 0.1 m: sample std of the yaw increments against 1 deg * sqrt(0.1)
    assert np.std(dyaw) == pytest.approx(math.radians(1.0) * math.sqrt(0.1), rel=0.05)
    # the reported pose covariance: yaw variance = sigma^2 * s
    assert b[-1].pose.covariance[35] == pytest.approx(math.radians(1.0) ** 2 * 400.0, rel=1e-6)
    # the seed decides
    tool(CARMEN, tmp_path / "s.log", tmp_path / "y2.bag", "--scale", 0, "--yaw-noise", 1.0, "--seed", 7)
    tool(CARMEN, tmp_path / "s.log", tmp_path / "y3.bag", "--scale", 0, "--yaw-noise", 1.0, "--seed", 8)
    e2 = odom_poses(read_bag(tmp_path / "y2.bag")["odometry"])[-1]
    e3 = odom_poses(read_bag(tmp_path / "y3.bag")["odometry"])[-1]
    assert e2[3] == pytest.approx(od[-1, 3], abs=1e-12) and abs(e3[3] - e2[3]) > 1e-6


@pytest.mark.parametrize("body, why", [
    ("FLASER 180 1 2 3\n", ":2: FLASER with 180 beams needs 189 fields"),
    ("FLASER x\n", ":2: FLASER without a beam count"),
    ("FLASER 3 1 2 a 0 0 0 0 0 0 1 h 1\n", ":2: FLASER field is not a number"),
    ("FLASER 3 1 2 3 0 0 0 0 0 0 1 h 1\nFLASER 4 1 2 3 4 0 0 0 0 0 0 2 h 2\n", ":3: FLASER with 4 beams, the first had 3"),
    ("FLASER 3 1 2 3 nan 0 0 0 0 0 1 h 1\n", ":2: FLASER pose or timestamp is not finite"),
    ("ODOM 0 0 0 0 0 0 1 h 1\n", ": no FLASER lines"),
])
def test_bad_logs(tmp_path, body, why):
    p = tmp_path / "bad.log"
    p.write_text("# header\n" + body)
    r = tool(CARMEN, p, tmp_path / "bad.bag", check=False)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and str(p) + why in r.stderr
    assert not (tmp_path / "bad.bag").exists()


def test_bad_options(tmp_path):
    write_log(tmp_path / "a.log", [(i, 0, 0) for i in range(3)])
    for args, why in ((["--step", "0"], "--step: must be > 0"), (["--scans", "1:2"], "leaves 1 scans"),
                      (["--laser-frame", "base_link"], "--laser-frame"), (["--yaw-noise", "-1"], "--yaw-noise")):
        r = tool(CARMEN, tmp_path / "a.log", tmp_path / "o.bag", *args, check=False)
        assert r.returncode == 1 and why in r.stderr, (args, r.stderr)
    r = tool(CARMEN, tmp_path / "missing.log", tmp_path / "o.bag", check=False)
    assert r.returncode == 1 and "cannot open" in r.stderr
    r = tool(CARMEN, tmp_path / "a.log", tmp_path / "nodir" / "o.bag", check=False)
    assert r.returncode == 1 and "cannot write" in r.stderr and r.stderr.count("\n") == 1


# -------------------------------------------------------------- relation_error

def _tum(path, poses, t0=0.0):
    with open(path, "w") as f:
        for i, (x, y, a) in enumerate(poses):
            f.write("%.6f %f %f 0 0 0 %.9f %.9f\n" % (t0 + i, x, y, math.sin(a / 2), math.cos(a / 2)))


def test_relation_error_known_answers(tmp_path):
    # Reference: an out-and-back corridor (30 m out, 30 m back 1 m to the side).
    ref = [(float(i), 0.0, 0.0) for i in range(31)] + [(30.0 - i, 1.0, math.pi) for i in range(31)]
    _tum(tmp_path / "ref.tum", ref)
    # Estimate: the same, rotated and shifted as a whole: every relation exact.
    c, s = math.cos(0.3), math.sin(0.3)
    _tum(tmp_path / "moved.tum", [(c * x - s * y + 5, s * x + c * y - 2, a + 0.3) for x, y, a in ref])
    tool(RELERR, "--ref", tmp_path / "ref.tum", "--est", tmp_path / "moved.tum", "--out", tmp_path / "r.json")
    r = json.load(open(tmp_path / "r.json"))
    assert r["all"]["trans_max_m"] < 1e-6 and r["all"]["rot_max_deg"] < 1e-4
    # loop pairs: i on the way out, j on the way back within 2 m and >= 20 m of path later
    pairs = rel.loop_pairs(rel.poses_of(np.array([[x, y, 0] for x, y, _ in ref]),
                                        np.array([[0, 0, math.sin(a / 2), math.cos(a / 2)] for _, _, a in ref])), 20, 2)
    assert r["loop"]["count"] == len(pairs) > 0
    assert all(abs(ref[i][0] - ref[j][0]) <= math.sqrt(3) and j >= 31 and i <= 30 for i, j in pairs)
    # Estimate: the way back 0.2 m further out (a misclosed loop):
    # consecutive relations exact except at the turn, loop relations off by about 0.2 m.
    est = ref[:31] + [(x, y + 0.2, a) for x, y, a in ref[31:]]
    _tum(tmp_path / "bent.tum", est)
    tool(RELERR, "--ref", tmp_path / "ref.tum", "--est", tmp_path / "bent.tum", "--out", tmp_path / "b.json")
    b = json.load(open(tmp_path / "b.json"))
    assert b["loop"]["trans_mean_m"] == pytest.approx(0.2, abs=1e-6)
    assert b["consecutive"]["count"] == 61 and b["consecutive"]["trans_max_m"] == pytest.approx(0.2, abs=1e-6)
    assert b["consecutive"]["trans_mean_m"] == pytest.approx(0.2 / 61, abs=1e-6)
    # bad input is one line naming the file
    (tmp_path / "bad.tum").write_text("1 2 3\n")
    e = tool(RELERR, "--ref", tmp_path / "ref.tum", "--est", tmp_path / "bad.tum", check=False)
    assert e.returncode == 1 and "bad.tum:1:" in e.stderr and e.stderr.count("\n") == 1


# ------------------------------------------------- radar_slam_offline --bag (LaserScan)

def _scan(stamp, frame="laser", n=90, inc=math.radians(2.0), rmax=20.0):
    m = LaserScan()
    m.header.stamp = rospy.Time.from_sec(stamp)
    m.header.frame_id = frame
    m.angle_min = -math.pi / 2
    m.angle_increment = inc
    m.angle_max = m.angle_min + (n - 1) * inc
    m.range_min, m.range_max = 0.1, rmax
    m.ranges = [3.0] * n
    return m


def _odom(stamp, x, child="base_link"):
    m = Odometry()
    m.header.stamp = rospy.Time.from_sec(stamp)
    m.header.frame_id, m.child_frame_id = "odom", child
    m.pose.pose.position.x = x
    m.pose.pose.orientation.w = 1.0
    return m


def _tf_odom(stamp, x):
    t = TransformStamped()
    t.header.stamp = rospy.Time.from_sec(stamp)
    t.header.frame_id, t.child_frame_id = "odom", "base_link"
    t.transform.translation.x = x
    t.transform.rotation.w = 1.0
    return TFMessage([t])


def _static(child="laser"):
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = "base_link", child
    t.transform.rotation.w = 1.0
    return TFMessage([t])


def _write(path, scans, odoms, static=True):
    with rosbag.Bag(str(path), "w") as b:
        if static:
            b.write("/tf_static", _static(), rospy.Time.from_sec(10))
        for k, m in enumerate(odoms):
            if isinstance(m, TFMessage):  # odometry on /tf odom -> base_link instead
                b.write("/tf", m, rospy.Time.from_sec(10 + 0.5 * k))
            else:
                b.write("odometry", m, rospy.Time.from_sec(10 + 0.5 * k))
        for k, m in enumerate(scans):  # recorded in this order, whatever the stamps say
            b.write("scan", m, rospy.Time.from_sec(10 + k))


def _good():
    return [_scan(10.0 + i) for i in range(5)], [_odom(10.0 + 0.5 * i, 0.05 * i) for i in range(10)]


def _bad_cases():
    s, o = _good()
    cases = []
    def case(name, scans=None, odoms=None, static=True, why=""):
        cases.append(pytest.param(scans or s, odoms or o, static, why, id=name))
    b = _scan(12.0); b.angle_increment = 0.0; b.angle_max = b.angle_min
    case("zero_increment", s[:2] + [b], why="scan message 3: angle_increment is 0")
    b = _scan(12.0); b.angle_max = 3.0
    case("angle_max", s[:2] + [b], why="scan message 3: angle_max 3 does not match")
    b = _scan(12.0); b.range_max = 0.05
    case("range_max", s[:2] + [b], why="scan message 3: range_max 0.05 is not above range_min 0.1")
    b = _scan(12.0); b.intensities = [1.0, 2.0]
    case("intensities", s[:2] + [b], why="scan message 3: intensities has 2 values for 90 ranges")
    b = _scan(12.0); b.ranges = [1.0]
    case("one_beam", s[:2] + [b], why="scan message 3: ranges has 1 beams")
    case("backwards", s[:3] + [_scan(11.0)], why="scan message 4: header.stamp 11 is not after the previous scan's (12)")
    case("other_frame", s[:2] + [_scan(12.0, frame="laser2")], why="scan message 3: header.frame_id 'laser2' differs")
    case("no_tf", static=False, why="scan message 1: header.frame_id 'laser' has no /tf_static from 'base_link'")
    case("wrong_type", [String("x")], why="topic 'scan' is std_msgs/String, not sensor_msgs/LaserScan")
    case("no_odometry", odoms=[String("x")], why="topic 'odometry' is std_msgs/String, not nav_msgs/Odometry")
    bo = _odom(10.2, 0.0); bo.pose.pose.orientation.w = 0.5
    case("quaternion", odoms=o[:1] + [bo], why="odometry message 2: pose.pose.orientation is not a unit quaternion")
    case("child_frame", odoms=o[:1] + [_odom(10.2, 0.0, child="imu")], why="odometry message 2: child_frame_id 'imu'")
    bo = _odom(10.2, float("nan"))
    case("nan_odometry", odoms=o[:1] + [bo], why="odometry message 2: pose.pose is not finite")
    case("odometry_backwards", odoms=o[:3] + [_odom(10.5, 0.0)],
         why="odometry message 4: header.stamp 10.500000 is before the previous one (11.000000)")
    tf = [_tf_odom(10.0 + 0.5 * i, 0.05 * i) for i in range(10)]
    case("tf_odometry", odoms=tf[:2] + [_tf_odom(11.0, float("inf"))] + tf[3:],
         why="/tf message 3 transform 1 (odom -> base_link): transform is not finite")
    bt = _tf_odom(11.0, 0.1); bt.transforms[0].transform.rotation.w = 2.0
    case("tf_quaternion", odoms=tf[:2] + [bt] + tf[3:],
         why="/tf message 3 transform 1 (odom -> base_link): transform.rotation is not a unit quaternion (norm 2)")
    return cases


@pytest.mark.parametrize("scans, odoms, static, why", _bad_cases())
def test_bad_scan_bags(tmp_path, run, scans, odoms, static, why):
    bag = tmp_path / "bad.bag"
    _write(bag, scans, odoms, static)
    r = run("radar_slam_offline", "--bag", bag, "--out", tmp_path / "out", check=False)
    assert r.returncode == 1, r.stdout
    assert r.stderr.count("\n") == 1 and why in r.stderr, r.stderr
    assert str(bag) in r.stderr


def test_scan_bag_without_odometry(tmp_path, run):
    s, _ = _good()
    _write(tmp_path / "b.bag", s, [])
    r = run("radar_slam_offline", "--bag", tmp_path / "b.bag", "--out", tmp_path / "out", check=False)
    assert r.returncode == 1 and "no odometry (topic 'odometry'" in r.stderr


def test_scan_bag_odometry_from_tf_when_the_topic_is_absent(tmp_path, run):
    s, o = _good()
    tf = [_tf_odom(10.0 + 0.5 * i, 0.05 * i) for i in range(10)]
    for name, odoms, source in (("topic", o, "odometry"), ("tf", tf, "/tf")):
        _write(tmp_path / (name + ".bag"), s, odoms)
        out = tmp_path / name
        run("radar_slam_offline", "--bag", tmp_path / (name + ".bag"), "--out", out)
        summ = json.load(open(out / "summary.json"))
        assert summ["odometry_source"] == source and summ["scans"] == 5, summ
    assert open(tmp_path / "topic" / "odometry.tum").read() == open(tmp_path / "tf" / "odometry.tum").read()


def test_scan_bag_options_refused(tmp_path, run):
    s, o = _good()
    _write(tmp_path / "b.bag", s, o)
    r = run("radar_slam_offline", "--bag", tmp_path / "b.bag", "--out", tmp_path / "o", "--scans-bag",
            tmp_path / "x.bag", check=False)
    assert r.returncode == 1 and "--scans-bag:" in r.stderr and "LaserScan bag" in r.stderr


def test_scan_bag_scanner_pose_and_fov(tmp_path, run):
    """A 270-deg scanner mounted 0.5 m ahead of base_link and turned 90 deg, in
    a room: the SLAM map's walls must land where they are (the scan frame comes
    from /tf_static, range and field of view from the messages)."""
    # Room: walls at x = -4, x = 8, y = -3, y = 5 (in odom). The robot drives
    # along +x at 0.5 m/s; the scanner 0.5 m ahead of base_link looks along +y.
    n, inc = 271, math.radians(1.0)
    def ray(ox, oy, a):
        best = 1e9
        dx, dy = math.cos(a), math.sin(a)
        for wall, along in ((-4, "x"), (8, "x"), (-3, "y"), (5, "y")):
            d = dx if along == "x" else dy
            o_ = ox if along == "x" else oy
            if abs(d) > 1e-9:
                t = (wall - o_) / d
                if t > 0:
                    best = min(best, t)
        return best
    scans = []
    for i in range(10):
        m = _scan(10.0 + i, n=n, inc=inc, rmax=30.0)
        m.angle_min = -math.radians(135)
        m.angle_max = m.angle_min + (n - 1) * inc
        m.ranges = [ray(0.5 + 0.5 * i, 0.0, math.pi / 2 + m.angle_min + k * inc) for k in range(n)]
        scans.append(m)
    odoms = [_odom(10.0 + 0.25 * i, 0.125 * i) for i in range(40)]
    st = _static()
    st.transforms[0].transform.translation.x = 0.5
    st.transforms[0].transform.rotation.z, st.transforms[0].transform.rotation.w = math.sin(math.pi / 4), math.cos(math.pi / 4)
    with rosbag.Bag(str(tmp_path / "room.bag"), "w") as b:
        b.write("/tf_static", st, rospy.Time.from_sec(10))
        for m in odoms:
            b.write("odometry", m, m.header.stamp)
        for m in scans:
            b.write("scan", m, m.header.stamp)
    out = tmp_path / "out"
    r = run("radar_slam_offline", "--bag", tmp_path / "room.bag", "--out", out)
    assert "LaserScan bag: 10 scans" in r.stdout
    summ = json.load(open(out / "summary.json"))
    assert summ["input"] == "laser_scan" and summ["scans"] == 10 and summ["slam"]["scans_used"] == 10
    assert summ["slam"]["nodes"] >= 3
    import yaml
    meta = yaml.safe_load(open(out / "map.yaml"))
    with open(out / "map.pgm", "rb") as f:
        assert f.readline().strip() == b"P5"
        line = f.readline()
        while line.startswith(b"#"):
            line = f.readline()
        w, h = map(int, line.split())
        f.readline()
        img = np.frombuffer(f.read(), dtype=np.uint8).reshape(h, w)
    res, (x0, y0, _) = meta["resolution"], meta["origin"]
    occ = np.argwhere(img < 50)  # occupied (dark)
    xs = x0 + (occ[:, 1] + 0.5) * res
    ys = y0 + (h - 1 - occ[:, 0] + 0.5) * res
    assert len(xs) > 100
    d = np.minimum.reduce([abs(xs + 4), abs(xs - 8), abs(ys + 3), abs(ys - 5)])
    assert np.median(d) < 0.05 and np.mean(d < 0.15) > 0.95
# ---------------------------------------------------- the real logs, shipped configuration

@pytest.mark.parametrize("log, cut", [("csail", "100:220"), ("aces", "280:400")])
def test_radish_loops_close(tmp_path, run, log, cut):
    """A 120-scan cut of each Radish log with its odometry made poor (1 deg/sqrt(m)
    yaw noise, 3 % scale error, seed 1: 20x the shipped prior): the shipped
    configuration must close the loops. The cuts' loop relations are off by
    0.54 m (ACES) and 1.49 m (CSAIL) with the odometry alone; closed, by 0.07 m
    (ACES) and 0.12-0.14 m
    (CSAIL: its corrected poses and its scans disagree by about that at a few
    places, whatever the odometry model). The issue's goal (0.10 m) is for the
    whole logs, in the README."""
    bag = tmp_path / (log + ".bag")
    tool(CARMEN, os.path.join(RADISH, log + "-corrected.log.gz"), bag, "--scans", cut, "--yaw-noise", 1.0,
         "--scale", 3, "--seed", 1)
    out = tmp_path / "out"
    run("radar_slam_offline", "--bag", bag, "--out", out)
    tool(RELERR, "--ref", tmp_path / (log + ".gt.tum"), "--est", out / "trajectory.tum", "--out", tmp_path / "s.json")
    tool(RELERR, "--ref", tmp_path / (log + ".gt.tum"), "--est", out / "odometry.tum", "--out", tmp_path / "o.json")
    s, o = json.load(open(tmp_path / "s.json")), json.load(open(tmp_path / "o.json"))
    assert s["loop"]["count"] >= 90
    assert o["loop"]["trans_mean_m"] > 0.5  # the odometry alone does not close them
    assert s["loop"]["trans_mean_m"] <= 0.15, s["loop"]
    assert s["loop"]["trans_mean_m"] <= o["loop"]["trans_mean_m"] / 5
    assert s["all"]["trans_mean_m"] <= 0.10, s["all"]
    summ = json.load(open(out / "summary.json"))
    assert summ["slam"]["loop_closures"] > 0


def test_odometry_covariance_is_used_when_present(tmp_path, run):
    """carmen_to_bag writes the noise model's pose covariance: the shipped
    configuration raises its odometry edges to it (counted in summary.json);
    with --no-covariance (zeros: unknown) it does not."""
    counts = {}
    for name, extra in (("cov", []), ("nocov", ["--no-covariance"])):
        bag = tmp_path / (name + ".bag")
        tool(CARMEN, os.path.join(RADISH, "aces-corrected.log.gz"), bag, "--scans", "280:330", "--yaw-noise", 1.0,
             "--scale", 3, "--seed", 1, *extra)
        run("radar_slam_offline", "--bag", bag, "--out", tmp_path / name)
        summ = json.load(open(tmp_path / name / "summary.json"))
        counts[name] = summ["odometry_noise_in_use"]["message_covariance_nodes"]
        assert summ["slam"]["nodes"] > 30
    assert counts["nocov"] == 0
    assert counts["cov"] > 30  # 1 deg/sqrt(m) against the prior's 0.05: every node with a turn or a metre
