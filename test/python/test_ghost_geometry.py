"""radar_slam_offline --set ghost.enabled=true on the bundled lap: the
behind-a-surface stage (with its shadow test, the default) halves the mirror
ghosts reaching the DDAF scans (measured 0.40x; the own-ray test with the
crossing test before it: 0.55x), cuts the multibounce ones, keeps >= 96 % of
the direct detections (measured 96.5 %; before: 95.5 %), and counts every point
it judged."""
import json
import os

BAG = "bags/garage_cars1_reflectors_low"


def _run(run, src_dir, out, *extra):
    out.mkdir()
    run("radar_slam_offline", "--bag", os.path.join(src_dir, BAG + ".bag"), "--out", out, "--no-slam",
        "--labels", os.path.join(src_dir, BAG + ".labels.csv.gz"), *extra)
    return json.load(open(out / "summary.json"))


def test_behind_surface_stage(run, src_dir, tmp_path):
    base = _run(run, src_dir, tmp_path / "base")
    ghost = _run(run, src_dir, tmp_path / "ghost", "--set", "ghost.enabled=true")
    assert "behind_surface_filter" not in base
    b, g = base["labels"]["reached_scans_ddaf"], ghost["labels"]["reached_scans_ddaf"]
    assert g["mirror"] <= 0.5 * b["mirror"], (b, g)
    assert g["multibounce"] <= 0.5 * b["multibounce"], (b, g)
    f = ghost["behind_surface_filter"]
    by_class = ghost["labels"]["by_class"]
    assert 1.0 - f["dropped_by_class"].get("direct", 0) / by_class["direct"] >= 0.96
    judged = f["kept"] + f["dropped_behind_surface"] + f["kept_no_map"] + f["kept_no_odometry"] + f["kept_no_mount"]
    assert judged == ghost["detections"]["raw"]  # every point counted once (no Doppler stage before it)
    assert ghost["labels"]["unmatched"] == 0
    assert f["dropped_behind_surface"] == sum(f["dropped_by_class"].values())


def test_bad_ghost_key_is_one_line(run, src_dir, tmp_path):
    p = run("radar_slam_offline", "--bag", os.path.join(src_dir, BAG + ".bag"), "--out", tmp_path, "--no-slam",
            "--set", "ghost.map_source=slam", check=False)
    assert p.returncode == 1
    assert "ghost.map_source" in p.stderr and "'slam' is not one of" in p.stderr, p.stderr
