"""The moving-object scenario (garage_cars1_moving): one simulated lap, then
radar_slam_offline --no-slam with its labels, without and with the Doppler
stage. Without it DDAF lets a large share of the car's and the pedestrian's
detections into its scans; the Doppler stage (whose per-cycle ego-motion sees
the movers as outliers) drops >= 90 % of them and keeps >= 95 % of the direct
detections."""
import json
import os


def _offline(run, sim, out, *extra):
    out.mkdir()
    run("radar_slam_offline", "--bag", str(sim) + ".bag", "--out", out, "--no-slam",
        "--labels", str(sim) + ".labels.csv", *extra)
    return json.load(open(out / "summary.json"))


def test_doppler_stage_keeps_moving_objects_out_of_the_scans(run, tmp_path):
    p = run("simulate_garage", "--scenario", "garage_cars1_moving", "--laps", "1", "--seed", "2",
            "--no-detections", "--out", tmp_path / "sim")
    assert "moving object(s)" in p.stdout, p.stdout
    sim = tmp_path / "sim" / "garage_cars1_moving"
    info = json.load(open(str(sim) + ".json"))
    assert info["by_class"]["moving"] > 1000, info["by_class"]
    assert sum(1 for o in info["objects"] if o.get("moving")) == 2

    base = _offline(run, sim, tmp_path / "base")
    dop = _offline(run, sim, tmp_path / "doppler", "--set", "doppler.enabled=true")
    labelled = base["labels"]["by_class"]
    assert labelled["moving"] == info["by_class"]["moving"]
    assert base["labels"]["unmatched"] == 0
    # Without the stage the movers reach the scans (the scenario does test something) ...
    assert base["labels"]["reached_scans_ddaf"]["moving"] >= 0.2 * labelled["moving"], base["labels"]
    # ... with it they are dropped, and the static world is kept.
    f = dop["doppler_filter"]
    assert f["dropped_by_class"]["moving"] >= 0.9 * labelled["moving"], f
    assert dop["labels"]["reached_scans_ddaf"].get("moving", 0) <= 0.05 * labelled["moving"], dop["labels"]
    assert f["dropped_by_class"].get("direct", 0) <= 0.05 * labelled["direct"], f
    assert f["clouds_unjudged"] == 0


def test_static_scenario_has_no_moving_class(run, tmp_path):
    run("simulate_garage", "--scenario", "garage_cars1_reflectors_low", "--laps", "1", "--no-detections",
        "--out", tmp_path)
    info = json.load(open(tmp_path / "garage_cars1_reflectors_low.json"))
    assert "moving" not in info["by_class"]
    assert not any(o.get("moving") for o in info["objects"])
    with open(tmp_path / "garage_cars1_reflectors_low.labels.csv") as f:
        assert not any(",moving," in line for line in f)
