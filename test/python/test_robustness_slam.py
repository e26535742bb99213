"""Issue 12: faults on the bus, carried through to the SLAM result. The
bundled lap (a simulated 52 s garage lap with ground truth) as a candump log
is given each fault, then run as the vehicle's data would be: candump_to_bag
(aggregator + EKF), radar_slam_offline (DDAF + SLAM), evaluate. Each case
asserts no crash, the books (every log line is a frame used or rejected by a
named reason, and the fault's frames under the reason they belong to,
exactly), and the SLAM raw ATE within BOUND (GAP_BOUND for the gap) of the
clean run's.

The faults (t from the log's first frame):
- FR silent from 10 to 15 s, then back;
- corrupt bursts: every radar frame cut to no payload in 0.5 s at 8, 20 and
  33 s, and one bit flipped in every radar detection frame in 0.5 s at 26 s;
- every line from 20 to 25 s written twice, and from 35 to 40 s one pair of
  successive detection frames of a unit in ten swapped (out of order);
- a 2 s gap (no line from 30 to 32 s);
- 4x the radar frames from 10 to 40 s: each radar frame with three copies
  from sensor ids 4, 5 and 6 (units not on the vehicle), the bus at ~4x.
"""
import gzip
import json
import os
import random
import re

import pytest

# m: raw ATE at most this above the clean run's (README "Faults carried to the SLAM"); the gap's
# 2 s without radar are dead reckoning (~5 m at the lap's speed), so its bound is wider.
BOUND = 0.05
GAP_BOUND = 0.08

LOG = "garage_cars1_reflectors_low"


def radar_sensor(can_id):
    """The sensor id of a radar frame (RadarState 0x2x1, cluster 0x6x0/0x7xx), else None."""
    if can_id & 0xF00 in (0x600, 0x700) or can_id & 0xF0F == 0x201:
        return (can_id >> 4) & 0x7
    return None


def parse(line):
    m = re.match(r"\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]+)#(\S*)$", line.strip())
    assert m, line
    return float(m.group(1)), m.group(2), int(m.group(3), 16), m.group(4)


def fmt(t, iface, can_id, data):
    return "(%.6f) %s %03X#%s\n" % (t, iface, can_id, data)


@pytest.fixture(scope="module")
def lines(src_dir):
    with gzip.open(os.path.join(src_dir, "bags", LOG + ".candump.gz"), "rt") as f:
        return [parse(l) for l in f]


def books(stdout):
    m = re.search(r"books: (\d+) lines = (\d+) frames used .*\+ (\d+) rejected by reason", stdout)
    assert m, stdout
    total, used, rejected = (int(g) for g in m.groups())
    reasons = {k: int(v) for k, v in re.findall(r"^  rejected (\w+) +(\d+)$", stdout, re.M)}
    assert sum(reasons.values()) == rejected, stdout
    assert total == used + rejected, stdout  # frames in = used + rejected by reason
    return total, reasons


def pipeline(run, src_dir, tmp_path, name, rows):
    d = tmp_path / name
    d.mkdir()
    log = d / "log.candump"
    with open(log, "w") as f:
        f.writelines(fmt(*r) for r in rows)
    r = run("candump_to_bag", log, d / "run.bag")
    total, reasons = books(r.stdout)
    assert total == len(rows), r.stdout
    out = d / "out"
    run("radar_slam_offline", "--bag", d / "run.bag", "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    report = d / "eval.json"
    run_eval = __import__("subprocess").run(
        [os.path.join(src_dir, "scripts", "evaluate"), "--gt", os.path.join(src_dir, "bags", LOG + ".gt.tum"),
         "--est", str(out / "trajectory.tum"), "--out", str(report)], capture_output=True, text=True)
    assert run_eval.returncode == 0, run_eval.stderr
    ate = json.loads(report.read_text())["ate"]["raw_rmse"]
    print("%s: raw ATE %.3f m, %d scans, rejected %s" % (name, ate, summary["scans"], reasons))
    return {"reasons": reasons, "ate": ate, "summary": summary}


@pytest.fixture(scope="module")
def clean(run, src_dir, lines, tmp_path_factory):
    return pipeline(run, src_dir, tmp_path_factory.mktemp("clean"), "clean", lines)


def added(res, clean):
    """Rejections by reason beyond the clean run's."""
    keys = set(res["reasons"]) | set(clean["reasons"])
    return {k: res["reasons"].get(k, 0) - clean["reasons"].get(k, 0) for k in keys
            if res["reasons"].get(k, 0) != clean["reasons"].get(k, 0)}


def within_bound(res, clean, bound=BOUND):
    assert res["ate"] <= clean["ate"] + bound, "raw ATE %.3f m, clean %.3f m" % (res["ate"], clean["ate"])
    assert res["summary"]["slam"]["scans_used"] > 0.8 * clean["summary"]["slam"]["scans_used"]


def test_the_clean_lap_is_the_baseline(clean):
    assert clean["ate"] < 0.2
    assert set(clean["reasons"]) <= {"vehicle_copy_ignored"}  # the other sensors' copies of speed and yaw rate


def test_a_radar_silent_for_five_seconds(run, src_dir, lines, clean, tmp_path):
    t0 = lines[0][0]
    rows = [r for r in lines if not (radar_sensor(r[2]) == 1 and 10.0 <= r[0] - t0 < 15.0)]
    assert len(rows) < len(lines)
    res = pipeline(run, src_dir, tmp_path, "silent_fr", rows)
    assert added(res, clean) == {}  # missing frames are no rejection
    within_bound(res, clean)


def test_bursts_of_corrupt_frames(run, src_dir, lines, clean, tmp_path):
    t0 = lines[0][0]
    rng = random.Random(12)
    rows, cut = [], 0
    for t, iface, i, data in lines:
        s = radar_sensor(i)
        if s is not None and any(a <= t - t0 < a + 0.5 for a in (8.0, 20.0, 33.0)):
            rows.append((t, iface, i, ""))  # no payload: every mapped message needs more
            cut += 1
        elif s is not None and i & 0xF0F == 0x701 and 26.0 <= t - t0 < 26.5:
            b = bytearray.fromhex(data)
            k = rng.randrange(len(b) * 8)
            b[k // 8] ^= 1 << (k % 8)
            rows.append((t, iface, i, b.hex().upper()))
        else:
            rows.append((t, iface, i, data))
    res = pipeline(run, src_dir, tmp_path, "corrupt", rows)
    extra = added(res, clean)
    assert extra.pop("wrong_dlc") == cut
    # What the cuts and flips leave: detections of a cut status frame, short or
    # displaced cycles; each a counted reason, none a frame lost.
    assert set(extra) <= {"detection_without_cycle", "more_detections_than_announced", "duplicate_detection",
                          "out_of_order_detection", "signal_out_of_range", "quality_without_detection"}, extra
    within_bound(res, clean)


def test_duplicated_and_out_of_order_frames(run, src_dir, lines, clean, tmp_path):
    t0 = lines[0][0]
    rows, dup, swapped, k = [], 0, 0, 0
    src = list(lines)
    i = 0
    while i < len(src):
        t, iface, cid, data = src[i]
        if 20.0 <= t - t0 < 25.0:
            rows += [src[i], src[i]]
            dup += 1
        elif (35.0 <= t - t0 < 40.0 and i + 1 < len(src) and cid & 0xF0F == 0x701 and src[i + 1][2] == cid
              and int(data[:2], 16) < int(src[i + 1][3][:2], 16)):
            k += 1
            if k % 10 == 0:  # the later detection first, each at the other's time
                rows += [(t, iface, cid, src[i + 1][3]), (src[i + 1][0], iface, cid, data)]
                swapped += 1
                i += 2
                continue
            rows.append(src[i])
        else:
            rows.append(src[i])
        i += 1
    assert dup > 10000 and swapped > 50
    res = pipeline(run, src_dir, tmp_path, "dup_ooo", rows)
    # A swapped pair: the detection that comes second is refused, and so is its quality frame.
    assert added(res, clean) == {"duplicate_frame": dup, "out_of_order_detection": swapped,
                                 "quality_without_detection": swapped}
    within_bound(res, clean)


def test_a_two_second_gap(run, src_dir, lines, clean, tmp_path):
    t0 = lines[0][0]
    rows = [r for r in lines if not 30.0 <= r[0] - t0 < 32.0]
    gone = [r for r in lines if 30.0 <= r[0] - t0 < 32.0]
    res = pipeline(run, src_dir, tmp_path, "gap", rows)
    extra = added(res, clean)
    # The other sensors' vehicle copies in the gap are not there to be ignored (sensor 0's are read).
    copies = sum(1 for r in gone if r[2] & 0xF0E == 0x300 and (r[2] >> 4) & 0x7 != 0)
    assert copies > 0 and extra.pop("vehicle_copy_ignored") == -copies
    # Across the gap: at most the frames of the cycle each unit had open,
    # detections without their status and quality frames without their detection.
    assert set(extra) <= {"detection_without_cycle", "quality_without_detection"}, extra
    assert sum(extra.values()) <= 4 * 2 * 64
    within_bound(res, clean, GAP_BOUND)


def test_four_times_the_frames_for_thirty_seconds(run, src_dir, lines, clean, tmp_path):
    t0 = lines[0][0]
    rows, copies = [], 0
    for t, iface, cid, data in lines:
        rows.append((t, iface, cid, data))
        if radar_sensor(cid) is not None and 10.0 <= t - t0 < 40.0:
            for s in (4, 5, 6):
                rows.append((t, iface, (cid & ~0x70) | (s << 4), data))
                copies += 1
    radar = sum(1 for r in lines if radar_sensor(r[2]) is not None and 10.0 <= r[0] - t0 < 40.0)
    assert copies == 3 * radar
    res = pipeline(run, src_dir, tmp_path, "load4x", rows)
    assert added(res, clean) == {"unit_not_configured": copies}
    within_bound(res, clean)
