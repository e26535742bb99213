"""The aggregator on the ARS408 bus as Continental documents it, every frame
encoded by cantools from config/ars408.dbc (test/tools/make_documented_bus.py):
quality on, off and mixed, with and without RadarState, padded to DLC 8,
quality before the general frames, vehicle frames at every sensor id, a unit
in object mode. Exact counts: every unit cycle is one published cycle, none
short, quality on every detection of a unit that sends it, no valid frame
rejected, one twist per vehicle update, and the books balance.
"""
import json
import os
import subprocess
import sys

import pytest

CASES = {
    "quality_on": [],
    "quality_off": ["--quality", "0,0,0,0"],
    "mixed_with_state": ["--quality", "1,0,1,0"],
    "mixed_without_state": ["--quality", "0,1,1,0", "--no-state"],
    "padded_dlc8": ["--pad8", "--quality", "1,0,0,1"],
    "quality_first": ["--quality-first", "--quality", "1,1,0,1"],
    "one_vehicle_copy": ["--vehicle-ids", "2", "--no-state"],
    "object_mode_unit": ["--objects", "2"],
}


def _bus(src_dir, tmp_path, args, seconds=6.0):
    log, exp = tmp_path / "bus.candump", tmp_path / "bus.json"
    gen = os.path.join(src_dir, "test", "tools", "make_documented_bus.py")
    subprocess.run([sys.executable, gen, os.path.join(src_dir, "config", "ars408.dbc"), str(log), str(exp),
                    "--seconds", str(seconds)] + args, check=True)
    return log, json.loads(exp.read_text())


def _aggregate(run, src_dir, log):
    out = run("can_test_tool", "aggregate", os.path.join(src_dir, "config", "tuktuk.yaml"), log).stdout
    return json.loads(out)


@pytest.mark.parametrize("case", sorted(CASES))
def test_documented_bus_assembles_whole(case, run, src_dir, tmp_path):
    log, exp = _bus(src_dir, tmp_path, CASES[case])
    got = _aggregate(run, src_dir, log)
    # The books: every frame is used or rejected by a named reason.
    assert got["frames"] == exp["frames"]
    assert got["used"] + sum(got["rejected"].values()) == got["frames"]
    object_frames = sum(u["object_frames"] for u in exp["units"])
    copies_ignored = (exp["vehicle_copies"] - 1) * 2 * exp["vehicle_updates"]
    expected_rejects = {}
    if copies_ignored:
        expected_rejects["vehicle_copy_ignored"] = copies_ignored
    if object_frames:
        expected_rejects["object_list_frame"] = object_frames
    assert got["rejected"] == expected_rejects, got["first_rejects"]
    assert got["twists"] == exp["vehicle_updates"]
    padded = "--pad8" in CASES[case]
    assert (got["padded"] > 0) == padded
    for u, e in zip(got["units"], exp["units"]):
        assert u["cycles"] == e["cycles"], u["name"]
        assert u["short_cycles"] == 0, u["name"]
        assert u["detections"] == u["published_detections"] == e["detections"], u["name"]
        assert u["with_quality"] == u["quality_frames"] == e["quality_frames"], u["name"]
        if e["send_quality"] and not e["object_mode"]:
            assert u["with_quality"] == u["detections"], u["name"]  # quality on every detection
        assert u["cycles_missing_quality"] == 0, u["name"]
        if "--no-state" not in CASES[case]:
            assert u["state_frames"] == e["state_frames"] > 0
            assert u["version_frames"] == e["version_frames"]
            assert u["output_type"] == (1 if e["object_mode"] else 2)
            assert u["send_quality"] == e["send_quality"]
            assert u["max_distance"] == 196
            assert u["version"] == "2.3.4"
        if padded:
            assert u["padded"] > 0


def test_a_unit_that_turns_quality_on_is_followed(run, src_dir, tmp_path):
    """Two logs back to back: quality off, then on (no RadarState). At most one
    cycle's quality frames per unit come after their cycle closed; they are
    named, and every later cycle carries its quality."""
    off, e_off = _bus(src_dir, tmp_path, ["--quality", "0,0,0,0", "--no-state", "--seed", "3"], seconds=2.0)
    on_dir = tmp_path / "on"
    on_dir.mkdir()
    on, e_on = _bus(src_dir, on_dir, ["--quality", "1,1,1,1", "--no-state", "--seed", "4"], seconds=2.0)
    # Shift the second log 2 s later and join them.
    lines = off.read_text().splitlines()
    for l in on.read_text().splitlines():
        t, rest = l.split(")", 1)
        lines.append("(%.6f)%s" % (float(t[1:]) + 2.0, rest))
    both = tmp_path / "both.candump"
    both.write_text("\n".join(lines) + "\n")
    got = _aggregate(run, src_dir, both)
    late = got["rejected"].get("quality_after_cycle_closed", 0)
    assert set(got["rejected"]) <= {"quality_after_cycle_closed", "vehicle_copy_ignored"}
    assert 0 < late <= 4 * 40  # the first quality cycle of each unit at most
    for u, a, b in zip(got["units"], e_off["units"], e_on["units"]):
        assert u["cycles"] == a["cycles"] + b["cycles"]
        assert u["short_cycles"] == 0
        assert u["sends_quality"] == 1
        assert u["quality_frames"] >= b["quality_frames"] - 40


def test_candump_to_bag_books_balance_on_a_documented_bus(run, src_dir, tmp_path):
    log, exp = _bus(src_dir, tmp_path, ["--pad8", "--quality", "1,0,1,0", "--objects", "3"], seconds=3.0)
    with open(log, "a") as f:
        f.write("this is not a candump line\n")
    out = run("candump_to_bag", "--config", os.path.join(src_dir, "config", "tuktuk.yaml"), log,
              tmp_path / "bus.bag").stdout
    books = [l for l in out.splitlines() if l.startswith("books:")]
    assert len(books) == 1, out
    assert "DO NOT BALANCE" not in books[0], out
    lines = exp["frames"] + 1
    assert books[0].startswith("books: %d lines = " % lines), out
    assert "rejected bad_log_line" in out
    assert "rejected object_list_frame" in out
