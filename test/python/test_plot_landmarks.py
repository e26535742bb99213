"""scripts/plot_landmarks: evaluate_landmarks' --json (the reflectors and the
landmarks it now carries) drawn per run over the floor plan; its refusals by name."""
import json
import os
import subprocess

BAG = os.path.join("bags", "garage_cars1_reflectors_low")
SCEN = "garage_cars1_reflectors_low"


def _plot(src_dir, *args):
    return subprocess.run([os.path.join(src_dir, "scripts", "plot_landmarks")] + [str(a) for a in args],
                          capture_output=True, text=True)


def _evaluate(bin_dir, src_dir, out, *extra):
    r = subprocess.run([os.path.join(bin_dir, "evaluate_landmarks"), "--bag", os.path.join(src_dir, BAG + ".bag"),
                        "--scenario", SCEN, "--json", str(out)] + list(extra), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


def test_the_json_carries_reflectors_and_landmarks_and_the_figure_draws_them(bin_dir, src_dir, tmp_path):
    now = _evaluate(bin_dir, src_dir, tmp_path / "now.json")
    before = _evaluate(bin_dir, src_dir, tmp_path / "before.json", "--set", "landmarks.ring_skip_candidates=0",
                       "--set", "landmarks.max_ring_ratio=0.8")
    for j in (now, before):
        assert [r["name"] for r in j["reflectors"]] == ["reflector_sw", "reflector_se", "reflector_ne_a",
                                                         "reflector_ne_b", "reflector_mid"]
        assert len(j["landmarks"]) == j["clustering"]["detections"]
        # One-to-one true positives can only be fewer than the landmarks near some reflector.
        assert sum(l["within_radius"] for l in j["landmarks"]) >= j["clustering"]["true_positives"]
        found = sum(r["nearest_landmark"] is not None and r["nearest_landmark"] <= j["radius"] for r in j["reflectors"])
        assert found == j["clustering"]["found"]
    out = tmp_path / "lm.png"
    r = _plot(src_dir, "--run", "now=%s" % (tmp_path / "now.json"), "--run", "before=%s" % (tmp_path / "before.json"),
              "--floorplan", os.path.join(src_dir, BAG + ".floorplan.yaml"), "--title", "bundled lap", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and "2 runs" in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000
    assert not [p for p in os.listdir(tmp_path) if ".part" in p]


def _minimal(**change):
    j = {"scenario": "s", "radius": 0.3, "clustering": {"detections": 1, "precision": 1.0, "recall": 1.0},
         "reflectors": [{"name": "r", "x": 1.0, "y": 2.0, "nearest_landmark": 0.1}],
         "landmarks": [{"id": 0, "x": 1.1, "y": 2.0, "within_radius": True}]}
    j.update(change)
    return j


def test_bad_input_is_refused_by_name_and_nothing_is_destroyed(src_dir, tmp_path):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(_minimal()))
    before = good.read_text()
    files = {
        "broken.json": '{"scenario": "s",\n "radius": ]\n',
        "list.json": "[1, 2]",
        "nokey.json": json.dumps({k: v for k, v in _minimal().items() if k != "landmarks"}),
        "nan.json": json.dumps(_minimal(landmarks=[{"x": float("nan"), "y": 0.0}])),
        "str.json": json.dumps(_minimal(reflectors=[{"x": "1", "y": 0.0}])),
        "norefl.json": json.dumps(_minimal(reflectors=[])),
        "other.json": json.dumps(_minimal(scenario="t")),
        "badscore.json": json.dumps(_minimal(clustering={"detections": 1, "precision": None, "recall": 1.0})),
        "nearstr.json": json.dumps(_minimal(landmarks=[{"x": 1.0, "y": 2.0, "nearest_object": "car_a"}])),
        "nearname.json": json.dumps(_minimal(landmarks=[{"x": 1.0, "y": 2.0, "nearest_object": {"name": 5}}])),
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe\x00garbage")
    run = lambda n: "r=%s" % (tmp_path / n)  # noqa: E731
    png = tmp_path / "f.png"
    cases = [
        (["--run", run("good.json"), "--out", good], "must end in .png"),
        (["--run", run("good.json"), "--out", tmp_path / "good.json.png", "--floorplan", tmp_path / "good.json.png"],
         "good.json.png"),
        (["--run", str(good), "--out", png], "expected LABEL=EVAL.json"),
        (["--run", "=%s" % good, "--out", png], "expected LABEL=EVAL.json"),
        (["--run", run("missing.json"), "--out", png], "missing.json: no such file"),
        (["--run", run("broken.json"), "--out", png], "broken.json: line 2: not JSON"),
        (["--run", run("bin.json"), "--out", png], "bin.json"),
        (["--run", run("list.json"), "--out", png], "list.json: not an evaluate_landmarks --json"),
        (["--run", run("nokey.json"), "--out", png], "nokey.json: no 'landmarks'"),
        (["--run", run("nan.json"), "--out", png], "nan.json: landmarks[0].x: not a finite number"),
        (["--run", run("str.json"), "--out", png], "str.json: reflectors[0].x: not a finite number"),
        (["--run", run("norefl.json"), "--out", png], "norefl.json: reflectors: empty"),
        (["--run", run("badscore.json"), "--out", png], "badscore.json: clustering.precision"),
        (["--run", run("nearstr.json"), "--out", png], "nearstr.json: landmarks[0].nearest_object: not an object"),
        (["--run", run("nearname.json"), "--out", png], "nearname.json: landmarks[0].nearest_object"),
        (["--run", run("good.json"), "--run", run("other.json"), "--out", png], "one scenario per figure"),
        (["--run", run("good.json"), "--out", png, "--floorplan", tmp_path / "nofp.yaml"], "nofp.yaml"),
    ]
    for args, needle in cases:
        r = _plot(src_dir, *args)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        assert r.stderr.startswith("plot_landmarks: ") and needle in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert good.read_text() == before
    assert not png.exists()
    r = _plot(src_dir, "--help")
    assert r.returncode == 0 and "LABEL=EVAL.json" in r.stdout
