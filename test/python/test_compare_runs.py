"""scripts/compare_runs, the maintainer's check that a change keeps the results
bit for bit: a build against itself is the same everywhere (the simulator and
the offline run are deterministic); a result that differs is found and named;
bad usage exits 2 naming what is wrong."""
import os
import subprocess


def _compare(src_dir, bin_dir, work, *extra):
    return subprocess.run([os.path.join(src_dir, "scripts", "compare_runs"), "--base-bin", bin_dir, "--new-bin", bin_dir,
                           "--work", str(work), "--laps", "1", "--seed", "3", *extra],
                          capture_output=True, text=True, timeout=900)


def test_a_build_against_itself_is_the_same_and_a_changed_result_is_named(src_dir, bin_dir, tmp_path):
    r = _compare(src_dir, bin_dir, tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = [l for l in r.stdout.splitlines() if l.startswith(("simulate_garage", "radar_slam_offline"))]
    assert len(lines) >= 7 + 4 + 1, r.stdout  # every simulator file, the run's files, summary.json
    assert all(" same" in l for l in lines), r.stdout
    # One pose of the base's trajectory moved by a micrometre, one count changed.
    traj = tmp_path / "base" / "offline" / "trajectory.tum"
    rows = traj.read_text().splitlines()
    f = rows[len(rows) // 2].split()
    f[1] = "%.9f" % (float(f[1]) + 1e-6)
    rows[len(rows) // 2] = " ".join(f)
    traj.write_text("\n".join(rows) + "\n")
    summary = tmp_path / "base" / "offline" / "summary.json"
    import json
    s = json.loads(summary.read_text())
    s["scans"] += 1
    summary.write_text(json.dumps(s))
    r = _compare(src_dir, bin_dir, tmp_path, "--reuse-base")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "radar_slam_offline trajectory.tum    DIFFERS" in r.stdout, r.stdout
    assert "/scans:" in r.stdout, r.stdout
    assert "map.pgm           same" in r.stdout, r.stdout


def test_bad_usage_is_one_line(src_dir, tmp_path):
    r = subprocess.run([os.path.join(src_dir, "scripts", "compare_runs"), "--base-bin", str(tmp_path), "--new-bin",
                        str(tmp_path), "--work", str(tmp_path / "w")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "no radar_slam_offline there" in r.stderr, r.stderr
