"""The tools tried as an adversary would. Each case crashed,
destroyed its input or gave silently wrong output before its fix; each now
refuses with one line naming the file and line / option / topic and field,
or counts what it dropped, and never writes over an input."""
import gzip
import json
import math
import os
import re
import shutil
import struct
import subprocess

import pytest

SECONDS = 15.67  # the first ~15.7 s of the bundled lap: 217 clouds at the 72 ms cycle (the log's density depends on the bus)


@pytest.fixture(scope="session")
def small_log(src_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("log")
    p = d / "lap.candump"
    with gzip.open(os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.candump.gz"), "rt") as f, open(p, "w") as o:
        t0 = None
        for line in f:
            t = float(line[1:line.index(")")])
            t0 = t if t0 is None else t0
            if t - t0 >= SECONDS:
                break
            o.write(line)
    return p


@pytest.fixture(scope="session")
def small_bag(run, small_log, tmp_path_factory):
    p = tmp_path_factory.mktemp("bag") / "lap.bag"
    run("candump_to_bag", small_log, p)
    return p


def one_line_error(r, *needles):
    assert r.returncode != 0, r.stdout + r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    err = r.stderr.strip().splitlines()
    assert err, "no error message"
    for n in needles:
        assert n in r.stderr, r.stderr
    return err


def rewrite_bag(src, dst, edit):
    """Copies a bag, passing every message through edit(topic, msg, t) -> msg or None."""
    import rosbag
    with rosbag.Bag(str(src)) as i, rosbag.Bag(str(dst), "w") as o:
        for topic, msg, t in i.read_messages(raw=False):
            m = edit(topic, msg, t)
            if m is not None:
                o.write(topic, m, t)


def sha(p):
    import hashlib
    return hashlib.sha256(open(p, "rb").read()).hexdigest()


# ----------------------------------------------------------- inputs destroyed

def test_candump_to_bag_refuses_its_input_as_output(run, small_log, tmp_path):
    log = tmp_path / "x.candump"
    shutil.copy(small_log, log)
    before = sha(log)
    os.symlink(log, tmp_path / "sym.bag")
    os.link(log, tmp_path / "hard.bag")
    for out in (log, tmp_path / "sym.bag", tmp_path / "hard.bag", tmp_path / "." / "x.candump"):
        r = run("candump_to_bag", log, out, check=False)
        one_line_error(r, "same file as the input")
        assert sha(log) == before


def test_offline_refuses_the_bag_as_scans_bag_or_as_an_output(run, small_bag, tmp_path):
    bag = tmp_path / "x.bag"
    shutil.copy(small_bag, bag)
    before = sha(bag)
    r = run("radar_slam_offline", "--bag", bag, "--scans-bag", bag, "--out", tmp_path / "o", "--no-slam", check=False)
    one_line_error(r, "same file as the input")
    (tmp_path / "o2").mkdir()
    os.symlink(bag, tmp_path / "o2" / "summary.json")
    r = run("radar_slam_offline", "--bag", bag, "--out", tmp_path / "o2", "--no-slam", check=False)
    one_line_error(r, "summary.json", "same file as the input")
    assert sha(bag) == before
    # Two outputs that are one file: the scans bag over one of the --out directory's files.
    r = run("radar_slam_offline", "--bag", bag, "--out", tmp_path / "o3", "--scans-bag", "%s/./o3/map.pgm" % tmp_path,
            "--no-slam", check=False)
    one_line_error(r, "--scans-bag:", "is also the --out output")
    assert not (tmp_path / "o3" / "map.pgm").exists()


def test_a_failed_conversion_leaves_no_output_and_keeps_an_old_one(run, small_log, tmp_path):
    gz = tmp_path / "t.candump.gz"
    data = gzip.compress(open(small_log, "rb").read())
    gz.write_bytes(data[: len(data) // 2])
    out = tmp_path / "t.bag"
    r = run("candump_to_bag", gz, out, check=False)
    err = one_line_error(r, str(gz) + ":", "gzip")
    assert not out.exists()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".part")]
    out.write_text("previous")
    r = run("candump_to_bag", gz, out, check=False)
    assert r.returncode == 1
    assert out.read_text() == "previous"


# ------------------------------------------------------- silently wrong or lost

def test_truncated_and_corrupt_gzip_logs_are_errors_with_file_and_line(run, small_log, tmp_path):
    data = bytearray(gzip.compress(open(small_log, "rb").read()))
    trunc = tmp_path / "trunc.candump.gz"
    trunc.write_bytes(bytes(data[: len(data) * 2 // 3]))
    corrupt = tmp_path / "corrupt.candump.gz"
    for i in range(len(data) // 3, len(data) // 3 + 200):
        data[i] ^= 0x5A
    corrupt.write_bytes(bytes(data))
    for gz in (trunc, corrupt):
        r = run("candump_to_bag", gz, tmp_path / "o.bag", check=False)
        err = one_line_error(r, "gzip")
        line = [e for e in err if str(gz) in e][0]
        assert int(line.split(str(gz) + ":")[1].split(":")[0]) > 0  # the line reached


def topic_edit(topic_name, fn, which):
    """edit() for rewrite_bag: fn(msg) on the messages of topic_name whose
    number (from 1) passes which(n); edit.state["n"] counts them all."""
    state = {"n": 0}

    def edit(topic, msg, t):
        if topic == topic_name:
            state["n"] += 1
            if which(state["n"]):
                fn(msg)
        return msg
    edit.state = state
    return edit


def cloud_edit(fn, which):
    return topic_edit("radar/points", fn, which)


def summary(d):
    return json.load(open(os.path.join(d, "summary.json")))


def test_a_cloud_layout_beyond_its_data_is_refused_and_counted(run, small_bag, tmp_path):
    bad = tmp_path / "bad.bag"

    def spoil(m):
        for f in m.fields:
            if f.name == "t":
                f.offset = 100000
    rewrite_bag(small_bag, bad, cloud_edit(spoil, lambda n: n == 50))
    r = run("radar_slam_offline", "--bag", bad, "--out", tmp_path / "o", "--no-slam", check=False)
    assert r.returncode == 0, r.stderr
    assert "cloud refused" in r.stderr and "offset 100000" in r.stderr
    s = summary(tmp_path / "o")
    assert s["dropped"]["clouds"] == {"bad_layout": 1}
    assert s["clouds"] == 216


def set_point_t(value, index=0):
    def spoil(m):
        off = [f.offset for f in m.fields if f.name == "t"][0]
        data = bytearray(m.data)
        struct.pack_into("<f", data, index * m.point_step + off, value)
        m.data = bytes(data)
    return spoil


@pytest.mark.parametrize("t", [1e30, 5.0, -1.0])
def test_point_times_outside_the_cycle_are_counted(run, small_bag, tmp_path, t):
    bad = tmp_path / "t.bag"
    rewrite_bag(small_bag, bad, cloud_edit(set_point_t(t), lambda n: n % 10 == 0))
    r = run("radar_slam_offline", "--bag", bad, "--out", tmp_path / "o", "--no-slam", check=False)
    assert r.returncode == 0, r.stderr
    s = summary(tmp_path / "o")
    assert s["dropped"]["t_out_of_range"] == 21
    assert "t outside" in r.stderr
    assert s["scans"] > 150


def test_summary_json_stays_valid_for_a_bag_path_with_quotes_backslashes_and_a_newline(run, small_bag, tmp_path):
    odd = tmp_path / 'lap "one" \\ c:\nnew.bag'
    os.symlink(small_bag, odd)
    r = run("radar_slam_offline", "--bag", odd, "--out", tmp_path / "o", "--no-slam", check=False)
    assert r.returncode == 0, r.stderr
    s = summary(tmp_path / "o")  # json.load: fails on an unescaped quote or newline
    assert s["bag"] == str(odd)
    assert s["scans"] > 150


def test_nan_odometry_is_refused_counted_and_never_written(run, small_bag, tmp_path):
    bad = tmp_path / "nan.bag"

    def spoil(m):
        m.pose.pose.position.x = float("nan")
    rewrite_bag(small_bag, bad, topic_edit("odometry", spoil, lambda n: 100 <= n < 119))
    out = tmp_path / "o"
    r = run("radar_slam_offline", "--bag", bad, "--out", out, check=False)
    assert r.returncode == 0, r.stderr
    assert summary(out)["dropped"]["odometry_non_finite"] == 19
    for f in ("odometry.tum", "trajectory.tum"):
        text = open(out / f).read()
        assert "nan" not in text.lower() and text.strip(), f
    assert "NaN/Inf refused" in r.stderr


def test_other_bad_odometry_is_refused_counted_and_named(run, small_bag, tmp_path):
    """Odometry poses with a quaternion far from unit length, another child
    frame, or a stamp before the previous one: each refused and counted
    (summary.json dropped.odometry_refused), the first named by message
    number, none written; the run goes on. One reader for both offline
    inputs (src/offline/bag_odometry.cpp)."""
    bad = tmp_path / "bad_odom.bag"
    state = {"n": 0, "prev": None}

    def edit(topic, msg, t):
        if topic == "odometry":
            state["n"] += 1
            n = state["n"]
            if n == 100:
                msg.pose.pose.orientation.w *= 1.5  # norm about 1.5
            elif n == 120:
                msg.child_frame_id = "imu_link"
            elif n == 140:
                import copy
                old = copy.deepcopy(state["prev"])  # the 139th's pose again, 1 s back
                old.header.stamp = msg.header.stamp - rospy_duration(1.0)
                return old
            state["prev"] = msg
        return msg
    rewrite_bag(small_bag, bad, edit)
    out = tmp_path / "o"
    r = run("radar_slam_offline", "--bag", bad, "--out", out, check=False)
    assert r.returncode == 0, r.stderr
    d = summary(out)["dropped"]
    assert d["odometry_refused"] == 3, d
    assert d["odometry_non_finite"] == 0, d
    assert "odometry message 100: pose.pose.orientation is not a unit quaternion (norm 1.5" in r.stderr, r.stderr
    assert "3 other odometry poses" in r.stderr, r.stderr
    good = sum(1 for _ in open(out / "odometry.tum"))
    assert good == state["n"] - 3, (good, state["n"])
    ts = [float(l.split()[0]) for l in open(out / "odometry.tum")]
    assert ts == sorted(ts)


def test_odometry_on_tf_only_is_read_from_tf_and_said(run, small_bag, tmp_path):
    """A radar bag whose odometry is on /tf (odom -> base_link) and not on an
    odometry topic: the same run, and summary.json says where it came from."""
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    import rosbag
    tf_bag = tmp_path / "tf_odom.bag"
    n = 0
    with rosbag.Bag(str(small_bag)) as i, rosbag.Bag(str(tf_bag), "w") as o:
        for topic, msg, t in i.read_messages():
            if topic == "odometry":
                n += 1
                tr = TransformStamped()
                tr.header = msg.header
                tr.child_frame_id = msg.child_frame_id or "base_link"
                p_, q = msg.pose.pose.position, msg.pose.pose.orientation
                tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z = p_.x, p_.y, p_.z
                tr.transform.rotation = q
                o.write("/tf", TFMessage([tr]), t)
            elif topic != "/tf":
                o.write(topic, msg, t)
    assert n > 100
    for bag, source in ((small_bag, "odometry"), (tf_bag, "/tf")):
        out = tmp_path / source.strip("/")
        r = run("radar_slam_offline", "--bag", bag, "--out", out, "--no-slam", check=False)
        assert r.returncode == 0, r.stderr
        s = summary(out)
        assert s["odometry_source"] == source, s
        assert s["scans"] > 150
    assert open(tmp_path / "odometry" / "odometry.tum").read() == open(tmp_path / "tf" / "odometry.tum").read()


def test_every_odometry_pose_refused_is_one_error_naming_the_count(run, small_bag, tmp_path):
    bad = tmp_path / "all_nan.bag"

    def spoil(m):
        m.pose.pose.orientation.w = float("nan")
    edit = topic_edit("odometry", spoil, lambda n: True)
    rewrite_bag(small_bag, bad, edit)
    assert edit.state["n"] > 100
    r = run("radar_slam_offline", "--bag", bad, "--out", tmp_path / "o", check=False)
    one_line_error(r, str(bad), "no odometry", "all %d refused" % edit.state["n"])
    assert "Traceback" not in r.stderr and "terminate" not in r.stderr


def test_a_truncated_bag_is_refused_naming_it(run, small_bag, tmp_path):
    cut = tmp_path / "cut.bag"
    data = open(small_bag, "rb").read()
    open(cut, "wb").write(data[: len(data) // 2])
    before = sha(cut)
    r = run("radar_slam_offline", "--bag", cut, "--out", tmp_path / "o", check=False)
    err = one_line_error(r, str(cut))
    assert len(err) <= 2, err
    assert sha(cut) == before  # the input is left as it was


def rospy_duration(s):
    import rospy
    return rospy.Duration.from_sec(s)


def test_cloud_stamps_jumping_back_keep_what_slam_had_built(run, small_bag, tmp_path):
    import rospy
    bad = tmp_path / "back.bag"
    first = {}

    def edit(topic, msg, t):
        if topic == "radar/points":
            first.setdefault("t", msg.header.stamp.to_sec())
            if msg.header.stamp.to_sec() > first["t"] + 6.0:
                msg.header.stamp -= rospy.Duration(3.0)
        return msg
    rewrite_bag(small_bag, bad, edit)
    # An output folder with a quote and a backslash: the segment's file names in
    # summary.json are escaped (json.load below fails on an unescaped quote).
    out = tmp_path / 'o "x" \\ y'
    r = run("radar_slam_offline", "--bag", bad, "--out", out, check=False)
    assert r.returncode == 0, r.stderr
    assert "SLAM restarted" in r.stderr, r.stderr
    seg = open(out / "segment_0.trajectory.tum").read().splitlines()
    assert len(seg) > 50
    assert os.path.getsize(out / "segment_0.graph") > 0
    s = summary(out)
    assert s["slam_earlier_segments"][0]["scans"] == len(seg)
    assert s["slam_earlier_segments"][0]["files"] == str(out / "segment_0") + ".*"
    # The restarted engine was fed odometry again: the later scans are used too.
    assert len(open(out / "trajectory.tum").read().splitlines()) > 20


def test_a_long_log_gap_is_warned_and_not_extrapolated(run, small_log, tmp_path):
    import rosbag
    lines = open(small_log).read().splitlines()
    gap = tmp_path / "gap.candump"
    with open(gap, "w") as o:
        for i, l in enumerate(lines):
            if i >= len(lines) // 2:
                ts = l[1:l.index(")")]
                l = "(%.6f)%s" % (float(ts) + 1000.0, l[l.index(")") + 1:])
            o.write(l + "\n")
    out = tmp_path / "gap.bag"
    r = run("candump_to_bag", gap, out, check=False)
    assert r.returncode == 0, r.stderr
    assert "gap of 1000" in r.stderr and "not extrapolated" in r.stderr, r.stderr
    xs = [abs(m.pose.pose.position.x) for _, m, _ in rosbag.Bag(str(out)).read_messages(topics=["odometry"])]
    assert max(xs) < 50.0  # ~11 s at 2.5 m/s; extrapolating 1000 s gave 2377 m


# ------------------------------------------------------------------- options

@pytest.mark.parametrize("setting,needle", [
    ("slam.map_resolution=1e-5", "--set slam.map_resolution"),
    ("slam.map_resolution=0", "--set slam.map_resolution"),
    ("slam.map_resolution=nan", "--set slam.map_resolution"),
    ("slam.odom_wait_tolerance=-1", "--set slam.odom_wait_tolerance"),
    ("slam.odom_wait_tolerance=nan", "--set slam.odom_wait_tolerance"),
    ("slam.map_scan_decimation=1e30", "--set slam.map_scan_decimation"),
    ("slam.map_update_certainty=2", "--set slam.map_update_certainty"),
    ("ddaf.buffer_size=4294967297", "--set ddaf.buffer_size"),
    ("ddaf.buffer_size=0", "buffer_size"),
    ("ddaf.max_range=inf", "max_range"),
    ("slam.lc_match_threads=17", "--set slam.lc_match_threads"),
    ("slam.lc_match_threads=-1", "--set slam.lc_match_threads"),
    ("slam.lc_match_threads=1.5", "--set slam.lc_match_threads"),
    ("slam.lc_match_threads=nan", "--set slam.lc_match_threads"),
    ("slam.lc_match_threads=", "--set slam.lc_match_threads"),
])
def test_every_option_is_bounded_and_named(run, small_bag, tmp_path, setting, needle):
    r = run("radar_slam_offline", "--bag", small_bag, "--out", tmp_path / "o", "--set", setting, check=False)
    err = one_line_error(r, needle)
    assert len(err) == 1, err


@pytest.mark.parametrize("section,key,value,says", [
    ("EdgeRegistrationDeciderParameters", "gate_xy", "nan", "must be a number in [0, 1000] m"),
    ("NodeRegistrationDeciderParameters", "odom_noise_estimate", "ture", "must be a switch"),
    ("OptimizerParameters", "window_nodes", "0", "must be a whole number in [1, 100000000]"),
])
def test_a_bad_ini_value_is_named_by_the_tool(run, src_dir, small_bag, tmp_path, section, key, value, says):
    # The engine's start-up error once kept only the first line of MRPT's
    # exception, its "==== MRPT exception ====" banner: the reason never
    # reached the user.
    lines, current, done = [], None, False
    with open(os.path.join(src_dir, "config", "graphslam.ini")) as f:
        for line in f:
            if line.startswith("["):
                current = line.strip()[1:-1]
            if current == section and re.match(re.escape(key) + r"\s*=", line):
                line, done = "%s = %s\n" % (key, value), True
            lines.append(line)
    assert done, key
    ini = tmp_path / "bad.ini"
    ini.write_text("".join(lines))
    r = run("radar_slam_offline", "--bag", small_bag, "--out", tmp_path / "o", "--set", "slam.ini_file=%s" % ini,
            check=False)
    err = one_line_error(r, "%s [%s]: %s (%s) %s" % (ini, section, key, value, says))
    assert len(err) == 1, err
    assert "====" not in r.stderr, r.stderr
    assert not (tmp_path / "o" / "trajectory.tum").exists()


@pytest.mark.parametrize("value", ["-1", "abc", "100001", "", "2.5", "nan", "inf", "99999999999999999999", "64x"])
def test_the_stage_queue_is_bounded_and_named(run, small_bag, tmp_path, value):
    r = run("radar_slam_offline", "--bag", small_bag, "--out", tmp_path / "o", "--stage-queue", value, check=False)
    err = one_line_error(r, "--stage-queue")
    assert len(err) == 1, err
    assert not (tmp_path / "o").exists()  # refused before any work


def test_the_stage_queue_and_the_matching_threads_leave_every_output_as_it_is(run, small_bag, tmp_path):
    outs = {}
    for name, args in [("one_thread", ["--stage-queue", "0"]), ("queue_1", ["--stage-queue", "1"]),
                       ("default", []), ("two_matchers", ["--set", "slam.lc_match_threads=2"])]:
        out = tmp_path / name
        r = run("radar_slam_offline", "--bag", small_bag, "--out", out, *args, check=False)
        assert r.returncode == 0, r.stderr
        outs[name] = {f: sha(out / f) for f in ("trajectory.tum", "map.pgm", "graph.graph", "decisions.log")}
    assert len(open(tmp_path / "default" / "trajectory.tum").read().splitlines()) > 50
    for name in ("queue_1", "default", "two_matchers"):
        assert outs[name] == outs["one_thread"], name


def test_simulate_garage_bounds_its_speed(run, tmp_path):
    for v in ("0.001", "nan", "-1", "9"):
        r = run("simulate_garage", "--scenario", "garage_cars1_reflectors_low", "--speed", v, "--out", tmp_path, check=False)
        one_line_error(r, "--speed")
    assert not os.listdir(tmp_path)


@pytest.mark.parametrize("args,needle", [
    (["--laps", "0"], "option --laps: 0 is outside [1, 1000]"),
    (["--seed", "-1"], "option --seed"),
    (["--start-time", "nan"], "option --start-time"),
    (["--speed", "0"], "option --speed: 0 is outside [0.2, 8] m/s"),
    (["--set", "sim.laps=1001"], "--set sim.laps: 1001 is outside"),
    (["--set", "sim.speed=slow"], "--set sim.speed: 'slow' is not a number or route"),
    (["--set", "sim.nope=1"], "--set sim.nope: unknown key (laps, speed, seed, start_time)"),
    (["--set", "laps=2"], "--set laps: unknown prefix (sim.)"),
    (["--set", "sim.laps"], "--set needs sim.KEY=VALUE"),
])
def test_simulate_garage_options_through_one_table(run, tmp_path, args, needle):
    r = run("simulate_garage", "--scenario", "garage_cars1_reflectors_low", *args, "--out", tmp_path, check=False)
    err = one_line_error(r, needle)
    assert len(err) == 1, err
    assert not os.listdir(tmp_path)


# ------------------------------------------------------------ validate_bag

def validate(src_dir, bag):
    return subprocess.run([os.path.join(src_dir, "scripts", "validate_bag"), str(bag)], capture_output=True, text=True)


def test_validate_bag_finds_missing_topics_wrong_types_bad_layouts_and_nan_poses(src_dir, small_bag, tmp_path):
    import rosbag
    from std_msgs.msg import String
    r = validate(src_dir, small_bag)
    assert r.returncode == 0, r.stdout + r.stderr
    no_points = tmp_path / "nopoints.bag"
    rewrite_bag(small_bag, no_points, lambda tp, m, t: None if tp == "radar/points" else m)
    r = validate(src_dir, no_points)
    assert r.returncode == 1 and "missing_topic" in r.stdout, r.stdout
    wrong = tmp_path / "wrong.bag"
    with rosbag.Bag(str(small_bag)) as i, rosbag.Bag(str(wrong), "w") as o:
        for tp, m, t in i.read_messages():
            o.write(tp if tp != "radar/points" else "radar/points_orig", m, t)
        o.write("radar/points", String(data="x"), t)
    r = validate(src_dir, wrong)
    assert r.returncode == 1 and "wrong_type" in r.stdout, r.stdout
    bad = tmp_path / "bad.bag"

    def spoil(m):
        m.fields[0].offset = 100000
    rewrite_bag(small_bag, bad, cloud_edit(spoil, lambda n: n == 3))
    r = validate(src_dir, bad)
    assert r.returncode == 1 and "bad_layout" in r.stdout and "Traceback" not in r.stderr, r.stdout + r.stderr
    nan = tmp_path / "nan.bag"

    def edit(tp, m, t):
        if tp == "odometry":
            m.pose.pose.orientation.w = float("nan")
        return m
    rewrite_bag(small_bag, nan, edit)
    r = validate(src_dir, nan)
    assert r.returncode == 1 and "nan_pose" in r.stdout, r.stdout
    tt = tmp_path / "tt.bag"
    rewrite_bag(small_bag, tt, cloud_edit(set_point_t(5.0), lambda n: n == 7))
    r = validate(src_dir, tt)
    assert r.returncode == 1 and "t_out_of_range" in r.stdout, r.stdout


# ---------------------------------------------------------------- evaluate

def test_evaluate_refuses_bad_input_in_one_line(src_dir, tmp_path):
    ev = os.path.join(src_dir, "scripts", "evaluate")
    good = tmp_path / "good.tum"
    good.write_text("".join("%d.0 %d 0 0 0 0 0 1\n" % (i, i) for i in range(20)))
    binary = tmp_path / "bin.tum"
    binary.write_bytes(bytes(range(256)) * 4)
    dup = tmp_path / "dup.tum"
    dup.write_text(good.read_text() + "5.0 5 0 0 0 0 0 1\n")
    cases = [
        (["--gt", binary, "--est", good, "--out", tmp_path / "r.json"], "bin.tum"),
        (["--gt", good, "--est", good, "--rpe-deltas", "1,x", "--out", tmp_path / "r.json"], "--rpe-deltas"),
        (["--gt", good, "--est", good, "--rpe-deltas", "-1", "--out", tmp_path / "r.json"], "--rpe-deltas"),
        (["--gt", good, "--est", good, "--out", tmp_path / "no" / "r.json"], "cannot write"),
        (["--gt", good, "--est", dup, "--out", tmp_path / "r.json"], "dup.tum:21"),
        (["--gt", good, "--est", good, "--max-diff", "nan", "--out", tmp_path / "r.json"], "--max-diff"),
    ]
    for args, needle in cases:
        r = subprocess.run([ev] + [str(a) for a in args], capture_output=True, text=True)
        err = one_line_error(r, needle)
        assert len(err) == 1, err
    r = subprocess.run([ev, "--gt", good, "--est", good, "--out", tmp_path / "r.json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_launch_files_do_not_open_the_master_wider(src_dir):
    """README 'Who may act on the vehicle': the launch files leave ROS_IP /
    ROS_HOSTNAME / ROS_MASTER_URI to the vehicle's environment and start no
    remote machines."""
    d = os.path.join(src_dir, "launch")
    for name in sorted(os.listdir(d)):
        text = open(os.path.join(d, name)).read()
        for bad in ("<machine", "ROS_IP", "ROS_HOSTNAME", "ROS_MASTER_URI", "0.0.0.0", "address="):
            assert bad not in text, "%s: %s" % (name, bad)


@pytest.mark.parametrize("args, needle", [
    (["--nodes", "20"], "--nodes 20 is outside [0.1, 10]"),
    (["--nodes", "nan"], "--nodes nan is outside [0.1, 10]"),
    (["--nodes", "0"], "--nodes 0 is outside [0.1, 10]"),
    (["--laps", "0"], "--laps must be at least 1"),
    (["--interval", "0"], "--interval must be > 0"),
    (["--interval", "nan"], "--interval must be > 0"),
])
def test_memory_over_time_refuses_bad_options_before_any_work(src_dir, tmp_path, args, needle):
    work = tmp_path / "w"
    r = subprocess.run([os.path.join(src_dir, "scripts", "memory_over_time"), "--work", str(work)] + args,
                       capture_output=True, text=True)
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert not work.exists(), "nothing simulated or written"


def _memory_over_time(src_dir):
    import importlib.machinery
    import importlib.util
    path = os.path.join(src_dir, "scripts", "memory_over_time")
    loader = importlib.machinery.SourceFileLoader("memory_over_time", path)
    spec = importlib.util.spec_from_loader("memory_over_time", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


AGGREGATOR_BOOKS = ("can_aggregator: frames 10, used 9, not used: unknown_id 1; clouds made 3, published 3; "
                    "stamp offset 1000.500000 s (published stamp = log time + offset)\n")


def test_memory_over_time_books_from_a_missing_empty_or_partial_log(src_dir, tmp_path, capsys):
    mot = _memory_over_time(src_dir)
    assert mot.print_books(str(tmp_path / "missing.log")) == {}
    assert "missing.log: No such file or directory" in capsys.readouterr().err
    (tmp_path / "empty.log").write_text("")
    assert mot.print_books(str(tmp_path / "empty.log")) == {}
    assert capsys.readouterr().out.count("no books printed") == 3
    (tmp_path / "part.log").write_bytes(b"\xff\xfe garbage\n[ WARN] x " + AGGREGATOR_BOOKS.encode() + b"ddaf: clouds rec")
    books = mot.print_books(str(tmp_path / "part.log"))
    out = capsys.readouterr().out
    assert list(books) == ["can_aggregator: frames"] and "stamp offset 1000.500000 s" in out
    assert out.count("no books printed") == 2  # the cut-off ddaf line and the missing SLAM line
    # no offset, no trajectory: said, nothing written
    mot.evaluate_replay(str(tmp_path), {}, str(tmp_path / "drive"))
    assert "no stamp offset" in capsys.readouterr().out
    mot.evaluate_replay(str(tmp_path), books, str(tmp_path / "drive"))
    assert "trajectory.tum" in capsys.readouterr().out
    assert not (tmp_path / "trajectory.log_time.tum").exists()


def test_memory_over_time_scores_the_replay_in_log_time(src_dir, tmp_path, capsys):
    # The ground truth in log time, the replay's trajectory the same poses
    # stamped log time + offset, with garbage rows among them: the rows are
    # named and skipped, the shift taken off, and the ATE is 0.
    mot = _memory_over_time(src_dir)
    gt = ["%.3f %.3f %.3f 0 0 0 0 1" % (100 + 0.1 * k, 0.25 * k, 0.01 * k * k) for k in range(200)]
    (tmp_path / "drive.gt.tum").write_text("\n".join(gt) + "\n")
    est = ["%.6f %s" % (float(r.split()[0]) + 1000.5, " ".join(r.split()[1:])) for r in gt[::3]]
    est[5] = "not a pose"
    est[9] = "nan 1 2"
    (tmp_path / "trajectory.tum").write_text("\n".join(est) + "\n")
    books = {"can_aggregator: frames": AGGREGATOR_BOOKS.strip()}
    mot.evaluate_replay(str(tmp_path), books, str(tmp_path / "drive"))
    out = capsys.readouterr().out
    assert "2 row(s) not a TUM pose, skipped (first at line 6)" in out, out
    assert "ATE rmse 0.000 m raw" in out, out
    report = json.load(open(tmp_path / "eval.json"))
    assert report["ate"]["poses"] == len(est) - 2
    assert report["ate"]["raw_rmse"] < 1e-6


def test_memory_over_time_refuses_a_work_dir_inside_the_repository(src_dir):
    r = subprocess.run([os.path.join(src_dir, "scripts", "memory_over_time"), "--work", os.path.join(src_dir, "out")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "inside the repository" in r.stderr, r.stderr


@pytest.mark.parametrize("env,needle", [
    ({"FUZZ_PARALLEL": "abc"}, "FUZZ_PARALLEL must be a whole number >= 1, got 'abc'"),
    ({"FUZZ_PARALLEL": "0"}, "FUZZ_PARALLEL must be a whole number >= 1, got '0'"),
    ({"FUZZ_PARALLEL": "-2"}, "FUZZ_PARALLEL must be a whole number >= 1, got '-2'"),
    ({"FUZZ_SECONDS": "1.5"}, "FUZZ_SECONDS must be a whole number of seconds, got '1.5'"),
    ({"FUZZ_RUNS": "1e6"}, "FUZZ_RUNS must be a whole number of executions, got '1e6'"),
])
def test_fuzz_refuses_bad_settings_before_building(src_dir, tmp_path, env, needle):
    # Refused by name, exit 2, and nothing built or written in FUZZ_WS.
    fuzz_ws = tmp_path / "fuzz_ws"
    r = subprocess.run(["bash", os.path.join(src_dir, "scripts", "fuzz.sh"), str(tmp_path / "ws")],
                       env=dict(os.environ, FUZZ_WS=str(fuzz_ws), **env), capture_output=True, text=True)
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert not fuzz_ws.exists()
