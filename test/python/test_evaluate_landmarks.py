"""evaluate_landmarks on the bundled lap: the clustering finds the reflectors and
beats every RCS threshold alone on precision; bad input is one line and exit 1."""
import json
import os

import pytest

BAG = "bags/garage_cars1_reflectors_low.bag"
SCEN = "garage_cars1_reflectors_low"


def test_clustering_against_rcs_threshold(run, src_dir, tmp_path):
    out = tmp_path / "lm.json"
    csv = tmp_path / "lm.csv"
    run("evaluate_landmarks", "--bag", os.path.join(src_dir, BAG), "--scenario", SCEN, "--json", out,
        "--landmarks-csv", csv)
    r = json.load(open(out))
    c = r["clustering"]
    assert c["reflectors"] == 5
    assert c["recall"] >= 0.8
    best_threshold = max(t["precision"] for t in r["rcs_threshold"].values())
    assert c["precision"] > 5 * best_threshold, (c, best_threshold)
    rows = open(csv).read().splitlines()
    assert rows[0].startswith("id,x,y,var_x,cov_xy,var_y")
    assert len(rows) - 1 == c["detections"]
    assert sum(int(l.split(",")[-1]) for l in rows[1:]) == c["true_positives"]


def test_bad_input_is_one_line(run, src_dir, tmp_path):
    bag = os.path.join(src_dir, BAG)
    for args, needle in [
        (["--bag", str(tmp_path / "missing.bag"), "--scenario", SCEN], "cannot read bag"),
        (["--bag", bag, "--scenario", "nope"], "unknown scenario 'nope'"),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.window=0"], "landmarks.window"),
        (["--bag", bag, "--scenario", SCEN, "--rcs-thresholds", "1,x"], "'x' is not a number"),
        (["--bag", bag, "--scenario", SCEN, "--poses", "gps"], "--poses"),
        (["--bag", bag, "--scenario", SCEN, "--json", bag], "refusing to overwrite"),
        (["--bag", bag, "--scenario", SCEN, "--json", str(tmp_path / "o"), "--clusters-csv", str(tmp_path / "o")],
         "--clusters-csv: %s is also the --json output" % (tmp_path / "o")),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.max_blocked_views=nan"], "landmarks.max_blocked_views"),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.sight_tolerance=0"], "landmarks.sight_tolerance"),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.extent_per_metre=nan"], "landmarks.extent_per_metre"),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.extent_per_metre=2"], "landmarks.extent_per_metre"),
        (["--bag", bag, "--scenario", SCEN, "--set", "landmarks.extent_per_metre="], "landmarks.extent_per_metre"),
        (["--bag", bag, "--scenario", SCEN, "--json", str(tmp_path / "o"), "--landmarks-csv",
          "%s/./o" % tmp_path], "is also the --json output"),
    ]:
        p = run("evaluate_landmarks", *args, check=False)
        assert p.returncode == 1, args
        assert needle in p.stderr, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert os.path.getsize(bag) > 1000000  # the input is untouched
    assert not (tmp_path / "o").exists()  # nothing written when two outputs are one file


def test_poses_from_a_tum_file(run, src_dir, tmp_path):
    # The ground truth as a TUM file gives the same figures as /ground_truth/odom ...
    bag = os.path.join(src_dir, BAG)
    gt = os.path.join(src_dir, "bags/garage_cars1_reflectors_low.gt.tum")
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--json", a)
    run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses-tum", gt, "--json", b)
    ca, cb = json.load(open(a))["clustering"], json.load(open(b))["clustering"]
    assert cb["recall"] >= 0.8 and abs(ca["precision"] - cb["precision"]) <= 0.15, (ca, cb)
    # ... a bad line is named, and the file is never an output.
    bad = tmp_path / "bad.tum"
    bad.write_text("1700000000.0 0 0 0 0 0 0 1\n1700000001.0 x 0 0 0 0 0 1\n")
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses-tum", bad, check=False)
    assert p.returncode == 1 and "bad.tum:2: not a TUM pose line" in p.stderr, p.stderr
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses-tum", bad, "--json", bad, check=False)
    assert p.returncode == 1 and "refusing to overwrite" in p.stderr
    assert bad.read_text().startswith("1700000000.0")


def test_relocating_the_observations(run, src_dir, tmp_path):
    # Clustered in the drifting odom frame, the bundled lap's landmarks miss every reflector; each observation
    # placed again by the ground truth (map <- odom at its time) brings them back, and placed again by the
    # poses they were clustered with, nothing moves.
    bag = os.path.join(src_dir, BAG)
    gt = os.path.join(src_dir, "bags/garage_cars1_reflectors_low.gt.tum")
    odo, rel, same, plain = (tmp_path / n for n in ("odo.json", "rel.json", "same.json", "plain.json"))
    run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses", "odometry", "--json", odo)
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses", "odometry", "--relocate-tum", gt,
            "--json", rel)
    assert "relocated with" in p.stdout and "0 landmark observations without a pose" in p.stdout, p.stdout
    co, cr = json.load(open(odo))["clustering"], json.load(open(rel))["clustering"]
    assert co["true_positives"] == 0, co
    assert cr["true_positives"] >= 3 and cr["precision"] >= 0.75, cr
    run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--json", plain)
    run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--relocate-tum", gt, "--json", same)
    jp, js = json.load(open(plain)), json.load(open(same))
    flat = lambda j: [v for l in j["landmarks"] for v in (l["x"], l["y"])]  # noqa: E731
    assert len(js["landmarks"]) == len(jp["landmarks"]) > 0
    assert flat(js) == pytest.approx(flat(jp), abs=1e-3)
    # Refusals: with --poses-tum, a bad line, the file as an output.
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--poses-tum", gt, "--relocate-tum", gt,
            check=False)
    assert p.returncode == 1 and "--relocate-tum: give the clustering's poses with --poses" in p.stderr, p.stderr
    bad = tmp_path / "bad.tum"
    bad.write_text("1700000000.0 0 0 0 0 0 0 1\n1700000001.0 0 0 0 0 0 nan 1\n")
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--relocate-tum", bad, check=False)
    assert p.returncode == 1 and "bad.tum:2: not a TUM pose line" in p.stderr, p.stderr
    p = run("evaluate_landmarks", "--bag", bag, "--scenario", SCEN, "--relocate-tum", bad, "--json", bad, check=False)
    assert p.returncode == 1 and "refusing to overwrite" in p.stderr
    assert bad.read_text().startswith("1700000000.0")


def test_false_landmarks_are_named_by_their_nearest_object(run, src_dir, tmp_path):
    # Loosened gates (no ring, no sight gate, a weaker mean RCS) let car scatterers through: each false
    # landmark must be named by a mapped object it lies on or beside, and counted by that object's kind.
    out = tmp_path / "loose.json"
    p = run("evaluate_landmarks", "--bag", os.path.join(src_dir, BAG), "--scenario", SCEN, "--json", out,
            "--set", "landmarks.max_ring_ratio=5", "--set", "landmarks.min_mean_rcs=8",
            "--set", "landmarks.max_blocked_views=1")
    r = json.load(open(out))
    c = r["clustering"]
    false = [l for l in r["landmarks"] if not l["within_radius"]]
    assert len(false) >= 3, c
    assert sum(c["false_by_nearest_object"].values()) == len(false)
    for l in false:
        near = l["nearest_object"]
        assert near["distance"] <= 0.3, l
        assert c["false_by_nearest_object"][near["kind"]] >= 1
        assert "false landmark %-3d" % l["id"] in p.stdout and near["name"] in p.stdout
    # Against an oracle this project did not write (matplotlib's point-in-polygon, numpy's segment distance),
    # on the cars of the scenario's world file: every false landmark here is named by its nearest car.
    import numpy as np
    import yaml
    from matplotlib.path import Path
    world = yaml.safe_load(open(os.path.join(src_dir, "config", "worlds", "garage.yaml")))
    start = world["route"]["start"]
    assert start["yaw_deg"] == 0  # the ground-truth frame is the start pose: a shift only
    cars = {}
    for c in world["cars"]["config1"]:
        yaw = np.radians(c["yaw_deg"])
        u, v = np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])
        ctr = np.array(c["center"], float) - [start["x"], start["y"]]
        cars[c["name"]] = np.array([ctr + sa * c["size"][0] / 2 * u + sb * c["size"][1] / 2 * v
                                    for sa, sb in ((1, 1), (-1, 1), (-1, -1), (1, -1))])

    def car_distance(q, corners):
        if Path(corners).contains_point(q):
            return 0.0
        d = []
        for a, b in zip(corners, np.roll(corners, -1, axis=0)):
            t = np.clip(np.dot(q - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            d.append(np.linalg.norm(q - (a + t * (b - a))))
        return min(d)
    for l in false:
        q = np.array([l["x"], l["y"]])
        dist = {n: car_distance(q, c) for n, c in cars.items()}
        best = min(dist, key=dist.get)
        assert l["nearest_object"]["kind"] == "car" and l["nearest_object"]["name"] == best, (l, best)
        assert abs(l["nearest_object"]["distance"] - dist[best]) < 1e-6, (l, dist[best])
    # The garage has no poles: no poles-too score.
    assert "with_poles" not in r and "poles too" not in p.stdout
    # The shipped gates: no false landmark on this lap, an empty count.
    run("evaluate_landmarks", "--bag", os.path.join(src_dir, BAG), "--scenario", SCEN, "--json", out)
    r = json.load(open(out))
    assert r["clustering"]["false_by_nearest_object"] == {} and r["clustering"]["precision"] == 1.0
    assert all(l["nearest_object"] is not None for l in r["landmarks"])


def test_help(run):
    p = run("evaluate_landmarks", "--help")
    assert "landmarks.min_mean_rcs" in p.stdout and "--poses" in p.stdout
