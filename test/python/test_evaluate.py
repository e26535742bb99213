"""scripts/evaluate against evo (evo_ape / evo_rpe's library) on the same TUM
files, and its map metrics on maps with known answers."""
import json
import math
import os
import subprocess

import numpy as np
import pytest
from evo.core import metrics, sync
from evo.tools import file_interface


def _tum(path, t, x, y, yaw):
    with open(path, "w") as f:
        for i in range(len(t)):
            f.write("%.6f %.6f %.6f 0 0 0 %.9f %.9f\n" % (t[i], x[i], y[i], math.sin(yaw[i] / 2), math.cos(yaw[i] / 2)))


def _trajectories(tmp_path, seed):
    rng = np.random.default_rng(seed)
    # Ground truth: a rounded-rectangle lap, 5 laps at 2.5 m/s, poses at 50 Hz.
    t = np.arange(0, 250, 0.02) + 1700000000.0
    s = 2.5 * (t - t[0])
    yaw = 2 * np.pi * s / 120.0 + 0.3 * np.sin(s / 7.0)
    x = np.cumsum(np.cos(yaw)) * 0.05
    y = np.cumsum(np.sin(yaw)) * 0.05
    gt = tmp_path / "gt.tum"
    _tum(gt, t, x, y, yaw)
    # Estimate: drifting, noisy, rotated and shifted, at 20 Hz with jittered stamps.
    te = t[::5][:-3] + rng.uniform(-0.004, 0.004, len(t[::5]) - 3)
    xe = np.interp(te, t, x) + 0.002 * (te - te[0]) + rng.normal(0, 0.05, len(te))
    ye = np.interp(te, t, y) - 0.001 * (te - te[0]) + rng.normal(0, 0.05, len(te))
    ya = np.interp(te, t, np.unwrap(yaw)) + rng.normal(0, 0.01, len(te))
    c, sn = math.cos(0.05), math.sin(0.05)
    xr, yr = c * xe - sn * ye + 1.5, sn * xe + c * ye - 0.7
    est = tmp_path / "est.tum"
    _tum(est, te, xr, yr, ya + 0.05)
    return gt, est


def _evaluate(src_dir, *args):
    r = subprocess.run([os.path.join(src_dir, "scripts", "evaluate")] + [str(a) for a in args],
                       capture_output=True, text=True)
    return r


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_matches_evo_to_a_millimetre(src_dir, tmp_path, seed):
    gt, est = _trajectories(tmp_path, seed)
    out = tmp_path / "report.json"
    r = _evaluate(src_dir, "--gt", gt, "--est", est, "--out", out)
    assert r.returncode == 0, r.stderr
    ours = json.loads(out.read_text())

    ref = file_interface.read_tum_trajectory_file(str(gt))
    est_t = file_interface.read_tum_trajectory_file(str(est))
    ref, est_t = sync.associate_trajectories(ref, est_t, max_diff=0.01)
    assert ours["ate"]["poses"] == ref.num_poses
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est_t))
    raw = ape.get_statistic(metrics.StatisticsType.rmse)
    for delta in (1, 10):
        rpe = metrics.RPE(metrics.PoseRelation.translation_part, delta=delta, delta_unit=metrics.Unit.meters,
                          all_pairs=False)
        rpe.process_data((ref, est_t))
        assert ours["rpe"]["%g" % delta]["pairs"] == len(rpe.error)
        assert ours["rpe"]["%g" % delta]["rmse"] == pytest.approx(rpe.get_statistic(metrics.StatisticsType.rmse), abs=1e-3)
    est_t.align(ref, correct_scale=False)
    ape_al = metrics.APE(metrics.PoseRelation.translation_part)
    ape_al.process_data((ref, est_t))
    aligned = ape_al.get_statistic(metrics.StatisticsType.rmse)
    assert ours["ate"]["raw_rmse"] == pytest.approx(raw, abs=1e-3)
    assert ours["ate"]["aligned_rmse"] == pytest.approx(aligned, abs=1e-3)
    assert raw > 1.0 > aligned  # the offset dominates the raw error; alignment removes it


def _map(path, occ, res=0.05, origin=(-5.0, -5.0)):
    h, w = occ.shape
    with open(str(path) + ".pgm", "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h))
        f.write(np.where(occ, 0, 254).astype(np.uint8).tobytes())
    with open(str(path) + ".yaml", "w") as f:
        f.write("image: %s.pgm\nresolution: %g\norigin: [%g, %g, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\n" % (os.path.basename(str(path)), res, origin[0], origin[1]))
    return str(path) + ".yaml"


def test_map_metrics_on_known_maps(src_dir, tmp_path):
    gt, est = _trajectories(tmp_path, 4)
    fp = np.zeros((200, 200), bool)
    fp[100, 20:180] = True  # a 8 m wall
    fp[20:180, 40] = True   # and a perpendicular one
    fp_yaml = _map(tmp_path / "fp", fp)
    for shift_cells, precision, recall in [(2, 1.0, 1.0), (6, 0.0, 0.0)]:  # 0.10 m and 0.30 m off
        m_yaml = _map(tmp_path / ("m%d" % shift_cells), np.roll(fp, shift_cells, axis=0))
        out = tmp_path / "r.json"
        r = _evaluate(src_dir, "--gt", gt, "--est", est, "--map", m_yaml, "--floorplan", fp_yaml, "--out", out)
        assert r.returncode == 0, r.stderr
        mm = json.loads(out.read_text())["map"]
        # The vertical wall shifted along itself still overlaps, the horizontal one is off by the shift.
        d = shift_cells * 0.05
        if precision == 1.0:
            assert mm["precision"] == pytest.approx(1.0)
            assert mm["recall"] == pytest.approx(1.0)
        else:
            assert mm["precision"] < 0.55 and mm["recall"] < 0.55
        assert 0.0 < mm["chamfer"] <= d + 1e-6


def test_recall_counts_surfaces_not_solid_interiors(src_dir, tmp_path):
    gt, est = _trajectories(tmp_path, 6)
    fp = np.zeros((200, 200), bool)
    fp[80:120, 80:120] = True  # a solid 2 m block (a parked car)
    ring = fp.copy()
    ring[81:119, 81:119] = False  # what a sensor sees: its outline
    fp_yaml, m_yaml = _map(tmp_path / "fp", fp), _map(tmp_path / "ring", ring)
    out = tmp_path / "r.json"
    # "all": only the interior cells within 0.2 m (4 cells) of the outline count:
    # a 40x40 block less the 32x32 core beyond reach, 576 of 1600.
    for cells, recall in (("surface", 1.0), ("all", (40 * 40 - 32 * 32) / 1600.0)):
        r = _evaluate(src_dir, "--gt", gt, "--est", est, "--map", m_yaml, "--floorplan", fp_yaml,
                      "--floorplan-cells", cells, "--out", out)
        assert r.returncode == 0, r.stderr
        mm = json.loads(out.read_text())["map"]
        assert mm["recall"] == pytest.approx(recall, abs=0.02), cells
        assert mm["precision"] == pytest.approx(1.0)


def test_a_map_equal_to_the_floor_plan_is_perfect(src_dir, tmp_path):
    gt = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.gt.tum")
    fp = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low.floorplan.yaml")
    out = tmp_path / "r.json"
    r = _evaluate(src_dir, "--gt", gt, "--est", gt, "--map", fp, "--floorplan", fp, "--out", out)
    assert r.returncode == 0, r.stderr
    rep = json.loads(out.read_text())
    assert rep["ate"]["raw_rmse"] == 0.0
    assert rep["map"]["precision"] == 1.0 and rep["map"]["recall"] == 1.0 and rep["map"]["chamfer"] == 0.0


def test_ghosts_rarely_fall_on_true_structure(src_dir, tmp_path):
    """With the floor plan itself as the map, direct returns land on occupied
    cells far more often than the labelled ghosts, which lie behind walls."""
    b = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low")
    out = tmp_path / "r.json"
    r = _evaluate(src_dir, "--gt", b + ".gt.tum", "--est", b + ".gt.tum", "--map", b + ".floorplan.yaml",
                  "--floorplan", b + ".floorplan.yaml", "--bag", b + ".bag", "--labels", b + ".labels.csv.gz",
                  "--out", out)
    assert r.returncode == 0, r.stderr
    g = json.loads(out.read_text())["ghosts_in_map"]
    assert g["unlabelled"] == 0
    assert g["direct"]["detections"] > 50000
    assert g["direct"]["in_occupied_cells"] > 0.4
    assert g["multibounce"]["in_occupied_cells"] < 0.02
    assert g["all_ghosts_and_clutter"]["in_occupied_cells"] < 0.05


def test_bad_input_names_the_file_and_line(src_dir, tmp_path):
    gt, est = _trajectories(tmp_path, 5)
    bad = tmp_path / "bad.tum"
    bad.write_text("1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n")
    r = _evaluate(src_dir, "--gt", gt, "--est", bad, "--out", tmp_path / "x.json")
    assert r.returncode == 1
    assert "bad.tum:2:" in r.stderr
    r = _evaluate(src_dir, "--gt", gt, "--est", tmp_path / "missing.tum", "--out", tmp_path / "x.json")
    assert r.returncode == 1 and "missing.tum" in r.stderr
    far = tmp_path / "far.tum"
    far.write_text("".join("%d 0 0 0 0 0 0 1\n" % (i + 10) for i in range(5)))
    r = _evaluate(src_dir, "--gt", gt, "--est", far, "--out", tmp_path / "x.json")
    assert r.returncode == 1 and "associate" in r.stderr


def test_an_output_that_is_an_input_is_refused_and_the_input_kept(src_dir, tmp_path):
    # evaluate --out GT.tum overwrote the ground truth with the report before
    # (exit 0). The same file by name, by another path, a symlink or a hard
    # link is refused with one line naming --out and the input; nothing changes.
    gt, est = _trajectories(tmp_path, 5)
    before = gt.read_bytes()
    link = tmp_path / "link.tum"
    link.symlink_to(gt)
    hard = tmp_path / "hard.tum"
    os.link(gt, hard)
    for out in (gt, tmp_path / "." / "gt.tum", link, hard):
        r = _evaluate(src_dir, "--gt", gt, "--est", est, "--out", out)
        assert r.returncode == 1, out
        assert "--out %s: is an input" % out in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert gt.read_bytes() == before
    r = _evaluate(src_dir, "--gt", gt, "--est", est, "--out", est)
    assert r.returncode == 1 and "is an input" in r.stderr
    assert not list(tmp_path.glob("*.part"))


def test_the_other_report_tools_refuse_an_input_as_output(src_dir, tmp_path):
    gt, est = _trajectories(tmp_path, 6)
    before = gt.read_bytes()
    relerr = os.path.join(src_dir, "scripts", "relation_error")
    r = subprocess.run([relerr, "--ref", str(gt), "--est", str(est), "--out", str(gt)], capture_output=True, text=True)
    assert r.returncode == 1 and "--out %s: is an input" % gt in r.stderr, r.stderr
    assert gt.read_bytes() == before
    b = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low")
    reach = os.path.join(src_dir, "scripts", "floorplan_reach")
    args = [reach, "--gt", str(gt), "--floorplan", b + ".floorplan.yaml", "--bag", b + ".bag",
            "--labels", b + ".labels.csv.gz"]
    r = subprocess.run(args + ["--out", str(gt)], capture_output=True, text=True)
    assert r.returncode == 1 and "--out %s: is an input" % gt in r.stderr, r.stderr
    assert gt.read_bytes() == before
    for bad in ("nan", "0", "-1", "inf"):
        r = subprocess.run(args + ["--tolerance", bad], capture_output=True, text=True)
        assert r.returncode == 1 and "--tolerance" in r.stderr and r.stderr.count("\n") == 1, (bad, r.stderr)
