"""radar_configure: its RadarConfiguration frames decoded by cantools from our
DBC, the refusals (live without --interface/--yes, bad values, a moving
vehicle) and the confirmation from a unit's RadarState in a recorded log."""
import os
import re

import cantools
import pytest


@pytest.fixture(scope="module")
def db(src_dir):
    return cantools.database.load_file(os.path.join(src_dir, "config", "ars408.dbc"), strict=True)


def _frame(line):
    m = re.match(r"\((\d+\.\d{6})\) (\w+) ([0-9A-F]{3})#([0-9A-F]*)$", line.strip())
    assert m, line
    return m.group(2), int(m.group(3), 16), bytes.fromhex(m.group(4))


VALID = ["MaxDistance", "SensorID", "RadarPower", "OutputType", "SendQuality", "SendExtInfo", "SortIndex",
         "StoreInNVM"]


def test_frames_decode_with_cantools_as_asked(run, db):
    cases = [
        (["--unit", "FL", "--output-type", "clusters", "--quality", "on"], 0x200,
         {"OutputType": 2, "SendQuality": 1}),
        (["--unit", "RL", "--max-distance", "250", "--rcs-threshold", "high", "--ext-info", "off"], 0x220,
         {"MaxDistance": 250, "RCS_Threshold": 1, "SendExtInfo": 0}),
        (["--unit", "RR", "--sensor-id", "5", "--output-type", "objects", "--quality", "off", "--no-store"], 0x230,
         {"SensorID": 5, "OutputType": 1, "SendQuality": 0}),
    ]
    for args, can_id, want in cases:
        iface, ident, data = _frame(run("radar_configure", *args).stdout)
        assert iface == "can0" and ident == can_id
        msg = db.get_message_by_frame_id(0x200)
        got = msg.decode(data, decode_choices=False)
        for k, v in want.items():
            assert got["RadarCfg_" + k] == v, (args, k)
        # Exactly the asked fields are valid; the rest stay as they are in the unit.
        for k in VALID + ["RCS_Threshold"]:
            valid = got["RadarCfg_%s_valid" % k]
            expect = 1 if (k in want or k == "StoreInNVM") else 0
            assert valid == expect, (args, k)
        assert got["RadarCfg_StoreInNVM"] == (0 if "--no-store" in args else 1)


@pytest.mark.parametrize("args,message", [
    (["--unit", "FL", "--quality", "on", "--yes"], "needs both --interface IFACE and --yes"),
    (["--unit", "FL", "--quality", "on", "--interface", "can0"], "needs both --interface IFACE and --yes"),
    (["--unit", "FL", "--quality", "on", "--interface", "can3", "--yes"], "is on can0"),
    (["--unit", "FL", "--quality", "on", "--interface", "can0", "--yes", "--dry-run"], "cannot be combined"),
    (["--quality", "on"], "--unit"),
    (["--unit", "XX", "--quality", "on"], "no unit 'XX'"),
    (["--unit", "FL"], "nothing to change"),
    (["--unit", "FL", "--max-distance", "1500"], "196..1200"),
    (["--unit", "FL", "--max-distance", "197"], "2 m steps"),
    (["--unit", "FL", "--sensor-id", "8"], "0..7"),
    (["--unit", "FL", "--sensor-id", "1"], "unit FR's"),
    (["--unit", "FL", "--output-type", "tracks"], "clusters or objects"),
    (["--unit", "FL", "--quality", "yes"], "on or off"),
])
def test_refusals_name_the_option(run, args, message):
    r = run("radar_configure", *args, check=False)
    assert r.returncode == 1
    assert r.stdout == ""
    assert message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_out_never_overwrites(run, tmp_path):
    out = tmp_path / "cfg.candump"
    out.write_text("keep\n")
    r = run("radar_configure", "--unit", "FL", "--quality", "on", "--out", out, check=False)
    assert r.returncode == 1 and "not overwriting" in r.stderr
    assert out.read_text() == "keep\n"


def _log(db, path, speed, state):
    sp = db.get_message_by_name("SpeedInformation")
    rs = db.get_message_by_name("RadarState")
    lines = []
    t = 1700000000000000
    for k in range(5):
        d = sp.encode({"RadarDevice_SpeedDirection": 1 if speed else 0, "RadarDevice_Speed": speed})
        lines.append("(%d.%06d) can0 300#%s" % (t // 10**6, t % 10**6, d.hex().upper()))
        t += 20000
    vals = {s.name: 0 for s in rs.signals}
    vals.update(state)
    d = rs.encode(vals)
    lines.append("(%d.%06d) can0 %03X#%s" % (t // 10**6, t % 10**6, 0x201 + 0x10 * state["RadarState_SensorID"],
                                           d.hex().upper()))
    path.write_text("\n".join(lines) + "\n")


def test_refuses_while_the_vehicle_moves(run, db, tmp_path):
    log = tmp_path / "moving.candump"
    _log(db, log, 1.5, {"RadarState_SensorID": 0, "RadarState_OutputTypeCfg": 2})
    r = run("radar_configure", "--unit", "FL", "--quality", "on", "--check-log", log, check=False)
    assert r.returncode == 1
    assert "vehicle reports motion (1.50 m/s at CAN id 0x300" in r.stderr
    assert r.stdout == ""


def test_confirms_from_the_units_radar_state(run, db, tmp_path):
    ok = tmp_path / "ok.candump"
    _log(db, ok, 0.0, {"RadarState_SensorID": 3, "RadarState_OutputTypeCfg": 2, "RadarState_SendQualityCfg": 1,
                       "RadarState_MaxDistanceCfg": 250})
    r = run("radar_configure", "--unit", "RR", "--output-type", "clusters", "--quality", "on", "--max-distance", "250",
            "--check-log", ok, check=False)
    assert r.returncode == 0, r.stderr
    assert "confirmed" in r.stdout
    bad = tmp_path / "bad.candump"
    _log(db, bad, 0.0, {"RadarState_SensorID": 3, "RadarState_OutputTypeCfg": 1, "RadarState_SendQualityCfg": 1,
                        "RadarState_MaxDistanceCfg": 196})
    r = run("radar_configure", "--unit", "RR", "--output-type", "clusters", "--quality", "on", "--max-distance", "250",
            "--check-log", bad, check=False)
    assert r.returncode == 3
    assert "output type: asked 2, unit reports 1" in r.stderr
    assert "max distance: asked 250, unit reports 196" in r.stderr
    # A new sensor id is confirmed at the new id.
    moved = tmp_path / "moved.candump"
    _log(db, moved, 0.0, {"RadarState_SensorID": 6})
    r = run("radar_configure", "--unit", "RR", "--sensor-id", "6", "--check-log", moved, check=False)
    assert r.returncode == 0, r.stderr


def test_help(run):
    out = run("radar_configure", "--help").stdout
    for word in ("--dry-run", "--interface", "--yes", "--sensor-id", "--output-type", "--quality", "--ext-info",
                 "--max-distance", "--rcs-threshold", "motion", "RadarState"):
        assert word in out
