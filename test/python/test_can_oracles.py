"""Our CAN layer against decoders and parsers we did not write.

* cantools decodes the same DBC: for 10,000 random payloads of every message
  our codec gives the same physical values.
* python-can's LogReader reads our candump files with identical frames.
* can-utils' log2asc / asc2log read our files and re-print identical frames.
"""
import json
import math
import os
import random
import re
import shutil
import subprocess

import cantools
import can
import pytest

N_PER_MESSAGE = 10000


def _candump_line(t_us, frame_id, extended, data):
    ident = ("%08X" if extended else "%03X") % frame_id
    return "(%010d.%06d) can0 %s#%s" % (t_us // 1000000, t_us % 1000000, ident, data.hex().upper())


def _random_frames(db, rng, mux_ok):
    lines, expected = [], []
    t = 1700000000000000
    for msg in db.messages:
        for _ in range(N_PER_MESSAGE):
            data = bytes(rng.getrandbits(8) for _ in range(msg.length))
            if msg.is_multiplexed():
                # Random bits everywhere except the selector, which gets a defined value
                # (cantools refuses undefined multiplexer values).
                mux = next(sg for sg in msg.signals if sg.is_multiplexer)
                value = rng.choice(sorted(mux_ok[msg.name]))
                active = {sg.name: 0 for sg in msg.signals
                          if sg.multiplexer_ids is None or value in sg.multiplexer_ids}
                active[mux.name] = value
                selector = msg.encode(active, scaling=False, strict=False)
                data = _set_bits(data, selector, mux)
            t += 100
            lines.append(_candump_line(t, msg.frame_id, msg.is_extended_frame, data))
            expected.append((msg, data))
    return lines, expected


def _set_bits(data, sel, signal):
    """Copies the multiplexer signal's bits from `sel` into `data`."""
    out = bytearray(data)
    for k in range(signal.length):
        if signal.byte_order == "little_endian":
            pos = signal.start + k
        else:  # cantools gives the Motorola MSB position as `start`; walk the sawtooth
            pos = signal.start
            for _ in range(k):
                pos = pos + 15 if pos % 8 == 0 else pos - 1
        byte, bit = divmod(pos, 8)
        if sel[byte] >> bit & 1:
            out[byte] |= 1 << bit
        else:
            out[byte] &= ~(1 << bit) & 0xFF
    return bytes(out)


def _close(a, b):
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-9)


@pytest.mark.parametrize("dbc", ["config/ars408.dbc", "test/data/multiplexed.dbc"])
def test_decode_matches_cantools(dbc, src_dir, run, tmp_path):
    path = os.path.join(src_dir, dbc)
    db = cantools.database.load_file(path, strict=True)
    mux_ok = {}
    for m in db.messages:
        if m.is_multiplexed():
            ids = set()
            for s in m.signals:
                if s.multiplexer_ids:
                    ids.update(s.multiplexer_ids)
            mux_ok[m.name] = ids
    rng = random.Random(1234)
    lines, expected = _random_frames(db, rng, mux_ok)
    log = tmp_path / "random.candump"
    log.write_text("\n".join(lines) + "\n")
    ours = json.loads(run("can_test_tool", "decode", path, log).stdout)
    assert len(ours) == len(expected) >= N_PER_MESSAGE * len(db.messages)
    mismatches = []
    for (msg, data), mine in zip(expected, ours):
        assert mine["id"] == msg.frame_id
        ref = msg.decode(data, decode_choices=False, scaling=True)
        if set(ref) != set(mine["signals"]):
            mismatches.append((msg.name, data.hex(), sorted(ref), sorted(mine["signals"])))
            continue
        for name, value in ref.items():
            if not _close(float(value), float(mine["signals"][name])):
                mismatches.append((msg.name, name, data.hex(), value, mine["signals"][name]))
    assert not mismatches, mismatches[:5]


def _truth(jsonl):
    with open(jsonl) as f:
        return [json.loads(l) for l in f]


def test_python_can_reads_our_candump(run, tmp_path):
    log, truth = tmp_path / "ours.candump", tmp_path / "truth.jsonl"
    run("can_test_tool", "random", 20000, 7, log, truth)
    frames = _truth(truth)
    msgs = list(can.CanutilsLogReader(str(log)))  # python-can's candump -l reader
    assert len(msgs) == len(frames) == 20000
    for m, f in zip(msgs, frames):
        assert m.timestamp == pytest.approx(f["t_us"] * 1e-6, abs=1e-6)
        assert m.channel == f["iface"]
        assert m.arbitration_id == f["id"]
        assert m.is_extended_id == f["ext"]
        assert m.is_remote_frame == f["rtr"]
        assert m.is_fd == f["fd"]
        if f["fd"]:
            assert m.bitrate_switch == f["brs"]
            assert m.error_state_indicator == f["esi"]
        if f["rtr"]:
            assert m.dlc == f["len"]
        else:
            assert bytes(m.data).hex() == f["data"]
    # And our reader agrees with the ground truth too.
    dumped = [json.loads(l) for l in run("can_test_tool", "dump", log).stdout.splitlines()]
    assert dumped == frames


@pytest.mark.skipif(shutil.which("log2asc") is None, reason="can-utils not installed")
def test_can_utils_reprints_our_frames_identically(run, tmp_path):
    log, truth = tmp_path / "ours.candump", tmp_path / "truth.jsonl"
    run("can_test_tool", "random", 5000, 11, log, truth)
    asc = tmp_path / "ours.asc"
    subprocess.run(["log2asc", "-I", str(log), "-O", str(asc), "can0", "can1"], check=True, capture_output=True)
    back = subprocess.run(["asc2log", "-I", str(asc)], check=True, capture_output=True, text=True).stdout
    theirs = [l.split() for l in back.splitlines() if l.startswith("(")]
    ours = [l.split() for l in log.read_text().splitlines()]
    assert len(theirs) == len(ours) == 5000
    t0_ours = float(ours[0][0][1:-1])
    t0_theirs = float(theirs[0][0][1:-1])
    for a, b in zip(ours, theirs):
        assert a[2] == b[2]  # the frame text, formatted by can-utils' own lib.c
        assert float(b[0][1:-1]) - t0_theirs == pytest.approx(float(a[0][1:-1]) - t0_ours, abs=2e-6)


def test_min_rcs_default_is_the_lowest_rcs_the_ars408_sends(src_dir, run):
    """ddaf.min_rcs's default (every detection binned) is the lowest value the
    ARS408's Cluster_RCS signal can carry, as cantools reads the public DBC:
    raising it, not this default, is what drops detections."""
    db = cantools.database.load_file(os.path.join(src_dir, "config", "ars408.dbc"), strict=True)
    sig = db.get_message_by_name("Cluster_1_General").get_signal_by_name("Cluster_RCS")
    lowest = sig.offset  # raw 0
    assert lowest == sig.minimum == -64
    assert sig.scale == 0.5 and sig.length == 8  # up to -64 + 255 * 0.5 = 63.5
    out = run("ddaf", "--help").stdout
    m = re.search(r"~min_rcs\s+(\S+)", out)
    assert m, out
    assert float(m.group(1)) == lowest
