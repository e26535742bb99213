"""scripts/floorplan_reach on the bundled lap: the map the radar allows grows
with the range of the returns taken, and in the garage 12 m reach it all."""
import json
import os
import subprocess


def test_reach_grows_with_range_and_covers_the_garage_at_12m(src_dir, tmp_path):
    b = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low")
    out = tmp_path / "reach.json"
    r = subprocess.run([os.path.join(src_dir, "scripts", "floorplan_reach"), "--gt", b + ".gt.tum",
                        "--floorplan", b + ".floorplan.yaml", "--bag", b + ".bag", "--labels", b + ".labels.csv.gz",
                        "--ranges", "3,6,12", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = json.load(open(out))["by_range"]
    assert [row["range_m"] for row in rows] == [3.0, 6.0, 12.0]
    recall = [row["recall"] for row in rows]
    chamfer = [row["chamfer"] for row in rows]
    assert recall[0] < recall[1] < recall[2]
    assert chamfer[0] > chamfer[1] > chamfer[2]
    # every garage surface lies within 12 m of the route: what the lap's direct
    # returns miss there is what they never hit (the SLAM map's recall is 0.70)
    assert recall[2] > 0.8
    assert chamfer[2] < 0.2
    assert "returns within  12.0 m" in r.stdout


def test_bad_ranges_are_refused_by_name(src_dir):
    r = subprocess.run([os.path.join(src_dir, "scripts", "floorplan_reach"), "--gt", "a", "--floorplan", "b",
                        "--bag", "c", "--labels", "d", "--ranges", "12,-1"], capture_output=True, text=True)
    assert r.returncode == 1
    assert "--ranges" in r.stderr
