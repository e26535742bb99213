"""scripts/write_report: the demo report's landmark section names what the false landmarks lie on
(evaluate_landmarks' clustering.false_by_nearest_object). Fixture: a make demo run's ddaf/summary.json
and eval_slam.json (its per-pose ATE series left out), test/data/report."""
import json
import os
import shutil
import subprocess
import sys


def _report(src_dir, tmp_path, landmarks):
    d = tmp_path / "demo"
    shutil.copytree(os.path.join(src_dir, "test", "data", "report"), d)
    if landmarks is not None:
        (d / "landmarks.json").write_text(json.dumps(landmarks))
    r = subprocess.run([sys.executable, os.path.join(src_dir, "scripts", "write_report"), "--dir", str(d)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return (d / "report.md").read_text()


def _landmarks(**clustering):
    c = {"detections": 5, "true_positives": 3, "precision": 0.6, "found": 3, "reflectors": 3, "recall": 1.0}
    c.update(clustering)
    return {"radius": 0.3, "clustering": c,
            "rcs_threshold": {"10.0": {"detections": 100, "true_positives": 2, "precision": 0.02, "found": 3,
                                       "reflectors": 3, "recall": 1.0}}}


def test_the_false_landmarks_are_named_by_kind(src_dir, tmp_path):
    md = _report(src_dir, tmp_path, _landmarks(false_by_nearest_object={"pole": 2, "car": 1}))
    assert "| clustering (x, y, RCS), time consistency | 5 | 0.600 | 1.000 (3/3) |" in md
    assert "False landmarks by the mapped object nearest to them: car 1, pole 2." in md


def test_no_false_landmark_says_none_and_an_older_json_says_nothing(src_dir, tmp_path):
    md = _report(src_dir, tmp_path, _landmarks(false_by_nearest_object={}))
    assert "False landmarks by the mapped object nearest to them: none." in md
    md = _report(src_dir, tmp_path / "old", _landmarks())  # before evaluate_landmarks named them
    assert "Corner-reflector landmarks" in md and "False landmarks by" not in md
    md = _report(src_dir, tmp_path / "none", None)  # no landmarks.json: no section
    assert "Corner-reflector landmarks" not in md
