"""scripts/plot_trajectories: a figure of trajectories against the ground
truth, with each run's ATE in its label, and its refusals by name."""
import math
import os
import subprocess


def _tum(path, poses):
    with open(path, "w") as f:
        for t, x, y, yaw in poses:
            f.write("%.6f %.6f %.6f 0 0 0 %.9f %.9f\n" % (t, x, y, math.sin(yaw / 2), math.cos(yaw / 2)))


def _run(src_dir, *args):
    return subprocess.run([os.path.join(src_dir, "scripts", "plot_trajectories")] + [str(a) for a in args],
                          capture_output=True, text=True)


def test_figure_of_two_runs_over_the_bundled_floor_plan(src_dir, tmp_path):
    b = os.path.join(src_dir, "bags", "garage_cars1_reflectors_low")
    gt = [(10.0 + 0.1 * k, 0.5 * k, 0.0, 0.0) for k in range(50)]
    _tum(tmp_path / "gt.tum", gt)
    _tum(tmp_path / "a.tum", [(t, x + 0.3, y, yaw) for t, x, y, yaw in gt])  # 0.3 m off: raw 0.300, aligned 0
    _tum(tmp_path / "b.tum", [(t, x, y + 1.0, yaw) for t, x, y, yaw in gt])
    out = tmp_path / "fig.png"
    r = _run(src_dir, "--gt", tmp_path / "gt.tum", "--est", "shifted=%s" % (tmp_path / "a.tum"),
             "--est", "run b, 1 m off=%s" % (tmp_path / "b.tum"), "--floorplan", b + ".floorplan.yaml",
             "--title", "two runs", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and "2 trajectories" in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000
    assert not [p for p in os.listdir(tmp_path) if ".part" in p]


def test_bad_input_is_refused_by_name_and_nothing_is_destroyed(src_dir, tmp_path):
    gt = [(10.0 + 0.1 * k, 0.5 * k, 0.0, 0.0) for k in range(10)]
    _tum(tmp_path / "gt.tum", gt)
    before = (tmp_path / "gt.tum").read_text()
    est = "run=%s" % (tmp_path / "gt.tum")
    cases = [
        (["--gt", tmp_path / "gt.tum", "--est", est, "--out", tmp_path / "gt.tum"], "must end in .png"),
        (["--gt", tmp_path / "gt.tum", "--est", str(tmp_path / "gt.tum"), "--out", tmp_path / "f.png"],
         "expected LABEL=FILE.tum"),
        (["--gt", tmp_path / "gt.tum", "--est", "=x.tum", "--out", tmp_path / "f.png"], "expected LABEL=FILE.tum"),
        (["--gt", tmp_path / "missing.tum", "--est", est, "--out", tmp_path / "f.png"], "missing.tum: cannot open"),
        (["--gt", tmp_path / "gt.tum", "--est", est, "--floorplan", tmp_path / "nofp.yaml", "--out",
          tmp_path / "f.png"], "nofp.yaml"),
    ]
    (tmp_path / "nan.tum").write_text("1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n")
    cases.append((["--gt", tmp_path / "gt.tum", "--est", "n=%s" % (tmp_path / "nan.tum"), "--out", tmp_path / "f.png"],
                  "nan.tum:2: NaN or Inf"))
    (tmp_path / "short.tum").write_text("1 0 0 0 0 0 0 1\n2 0 0\n")
    cases.append((["--gt", tmp_path / "gt.tum", "--est", "s=%s" % (tmp_path / "short.tum"), "--out", tmp_path / "f.png"],
                  "short.tum:2: expected 8 columns"))
    (tmp_path / "empty.tum").write_text("")
    cases.append((["--gt", tmp_path / "empty.tum", "--est", est, "--out", tmp_path / "f.png"],
                  "empty.tum: fewer than 2 poses"))
    (tmp_path / "in.png").write_bytes(b"not a figure")
    cases.append((["--gt", tmp_path / "gt.tum", "--est", est, "--floorplan", tmp_path / "in.png",
                   "--out", tmp_path / "in.png"], "is an input"))
    for args, want in cases:
        r = _run(src_dir, *args)
        assert r.returncode == 1, (args, r.stdout)
        assert want in r.stderr, (want, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert (tmp_path / "gt.tum").read_text() == before
    assert (tmp_path / "in.png").read_bytes() == b"not a figure"
    assert not (tmp_path / "f.png").exists()
