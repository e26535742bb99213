"""scripts/edge_error: a graph's edges against the ground truth, on a graph
made here (the truth is known exactly), and its refusals by name."""
import json
import math
import os
import subprocess

import pytest


def _tum(path, poses):
    with open(path, "w") as f:
        for t, x, y, yaw in poses:
            f.write("%.6f %.6f %.6f 0 0 0 %.9f %.9f\n" % (t, x, y, math.sin(yaw / 2), math.cos(yaw / 2)))


def _rel(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, b[2] - a[2])


@pytest.fixture
def case(tmp_path):
    """Four true poses on a square; the estimate is the truth moved by 1 m
    (node times come from the estimate); sequential edges exact, one loop
    closure 0.5 m off along x with information 100 / m^2."""
    truth = [(10.0, 0, 0, 0), (11.0, 2, 0, math.pi / 2), (12.0, 2, 2, math.pi), (13.0, 0, 2, -math.pi / 2)]
    est = [(t, x + 1.0, y, yaw) for t, x, y, yaw in truth]
    _tum(tmp_path / "gt.tum", truth + [(14.0, 0, 0, 0)])
    _tum(tmp_path / "est.tum", [(9.5, 5, 5, 0)] + est)  # a scan that is no node
    lines = ["VERTEX_SE2 %d %.9f %.9f %.9f" % (i, x, y, yaw) for i, (_, x, y, yaw) in enumerate(est)] + ["FIX 0"]
    for i in range(3):
        d = _rel(truth[i][1:], truth[i + 1][1:])
        lines.append("EDGE_SE2 %d %d %.9f %.9f %.9f 1000 0 0 1000 0 1000" % (i, i + 1, *d))
    d = _rel(truth[0][1:], truth[3][1:])
    lines.append("EDGE_SE2 0 3 %.9f %.9f %.9f 100 0 0 100 0 100" % (d[0] + 0.5, d[1], d[2]))
    (tmp_path / "graph.graph").write_text("\n".join(lines) + "\n")
    return tmp_path


def _run(src_dir, *args):
    return subprocess.run([os.path.join(src_dir, "scripts", "edge_error")] + [str(a) for a in args],
                          capture_output=True, text=True)


def test_edges_are_measured_against_the_truth(src_dir, case):
    out = case / "report.json"
    r = _run(src_dir, "--graph", case / "graph.graph", "--est", case / "est.tum", "--gt", case / "gt.tum",
             "--worst", 1, "--out", out)
    assert r.returncode == 0, r.stderr
    rep = json.load(open(out))
    assert rep["nodes_timed"] == 4 and rep["untimed_edges"] == 0
    s, lc = rep["sequential"], rep["loop_closures"]
    assert s["count"] == 3 and s["xy_max_m"] < 1e-6 and s["yaw_max_deg"] < 1e-5 and s["wrong"] == 0
    assert lc["count"] == 1 and lc["wrong"] == 1
    assert lc["xy_max_m"] == pytest.approx(0.5, abs=1e-6)
    assert lc["mahalanobis2_median"] == pytest.approx(100 * 0.25, rel=1e-4)
    assert rep["worst_loop_closures"][0]["from"] == 0 and rep["worst_loop_closures"][0]["to"] == 3
    assert "wrong (> 0.3 m or > 1 deg) 1" in r.stdout
    # a looser bar calls the closure right
    r = _run(src_dir, "--graph", case / "graph.graph", "--est", case / "est.tum", "--gt", case / "gt.tum",
             "--xy", 0.6, "--out", out)
    assert r.returncode == 0 and json.load(open(out))["loop_closures"]["wrong"] == 0


def test_bad_input_is_named_and_nothing_is_destroyed(src_dir, case):
    g = case / "graph.graph"
    args = ["--est", case / "est.tum", "--gt", case / "gt.tum"]
    before = g.read_text()
    # the report may not overwrite an input
    r = _run(src_dir, "--graph", g, *args, "--out", g)
    assert r.returncode == 1 and "is an input" in r.stderr and g.read_text() == before
    for bad, want in (("EDGE_SE2 0 3 1 2 nan 1 0 0 1 0 1", ":6: NaN or Inf"),
                      ("EDGE_SE2 0 9 1 2 3 1 0 0 1 0 1", ":6: edge 0 -> 9 names vertex 9"),
                      ("EDGE_SE2 0 3 1 2", ":6: EDGE_SE2 needs"),
                      ("VERTEX_SE2 x 1 2 3", ":6: 'x' is not a vertex id"),
                      ("VERTEX_SE2 2 1 2 3", ":6: vertex 2 given twice"),
                      ("VERTEX_XYZ 2 1 2 3", ":6: unknown record")):
        lines = before.splitlines()
        lines.insert(5, bad)
        p = case / "bad.graph"
        p.write_text("\n".join(lines) + "\n")
        r = _run(src_dir, "--graph", p, *args)
        assert r.returncode == 1, bad
        assert "bad.graph" + want in r.stderr, (bad, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    for opt, val in (("--xy", "0"), ("--yaw", "nan"), ("--max-diff", "-1"), ("--worst", "-2")):
        r = _run(src_dir, "--graph", g, *args, opt, val)
        assert r.returncode == 1 and opt in r.stderr, (opt, r.stderr)
    # empty, comments only, and not text at all
    for name, data, want in (("empty.graph", b"", "no VERTEX_SE2"), ("comments.graph", b"# nothing\n\n", "no VERTEX_SE2"),
                             ("binary.graph", b"VERTEX_SE2 0 0 0 0\n\xff\xfe\x00garbage\n", "not a text file")):
        (case / name).write_bytes(data)
        r = _run(src_dir, "--graph", case / name, *args)
        assert r.returncode == 1 and name + ":" in r.stderr and want in r.stderr, (name, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    r = _run(src_dir, "--graph", case / "missing.graph", *args)
    assert r.returncode == 1 and "missing.graph: cannot open" in r.stderr
    # no node of the graph at any scan of the trajectory: said, not guessed
    _tum(case / "far.tum", [(1.0, 50, 50, 0), (2.0, 60, 60, 0)])
    r = _run(src_dir, "--graph", g, "--est", case / "far.tum", "--gt", case / "gt.tum")
    assert r.returncode == 1 and "fewer than 2 nodes" in r.stderr
