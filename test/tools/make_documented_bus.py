#!/usr/bin/env python3
"""Writes a candump log of ARS408 units as Continental's "Technical
Documentation ARS 4-A" describes their bus, every frame encoded by cantools
(an encoder we did not write) from our DBC, and a JSON file with what an
aggregator must make of it.

Per unit and cycle (default 72 ms, the units not synchronised):
Cluster_0_Status, then all Cluster_1_General frames (ids 0..N-1), then, when
the unit's SendQuality is on, all Cluster_2_Quality frames; RadarState and
VersionID about once a second. A unit in object mode sends Obj_0_Status and
Obj_1_General frames instead. The vehicle sends SpeedInformation and
YawRateInformation to every sensor id (0x300/0x301 + 0x10 * id) at 50 Hz.
Frames follow each other 0.25 ms apart (an 8-byte frame at 500 kbit/s).

usage: make_documented_bus.py DBC OUT.candump OUT.json [--seconds S]
       [--quality 1,1,0,0] [--objects UNIT,...] [--pad8] [--vehicle-ids 0,1,2,3]
       [--cycle 0.072] [--seed N] [--no-state] [--quality-first]
"""
import argparse
import json
import random
import sys

import cantools

T0 = 1700000000.0
FRAME = 0.00025  # s per frame on a 500 kbit/s bus


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dbc")
    ap.add_argument("out")
    ap.add_argument("expected")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--quality", default="1,1,1,1", help="SendQuality per unit (sensor ids 0..)")
    ap.add_argument("--objects", default="", help="sensor ids in object mode")
    ap.add_argument("--pad8", action="store_true", help="pad every frame to DLC 8")
    ap.add_argument("--vehicle-ids", default="0,1,2,3", help="sensor ids the vehicle frames are sent to")
    ap.add_argument("--cycle", type=float, default=0.072)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-state", action="store_true", help="no RadarState / VersionID frames")
    ap.add_argument("--quality-first", action="store_true",
                    help="quality frames before the general frames (the other order, accepted too)")
    a = ap.parse_args(argv)
    db = cantools.database.load_file(a.dbc, strict=True)
    msg = {m.name: m for m in db.messages}
    rng = random.Random(a.seed)
    quality = [int(q) for q in a.quality.split(",")]
    objects = {int(x) for x in a.objects.split(",") if x != ""}
    vehicle_ids = [int(x) for x in a.vehicle_ids.split(",") if x != ""]
    events = []  # (t, seq, can id, data)
    seq = [0]

    def emit(t, m, sensor, values):
        data = m.encode(values, strict=True)
        if a.pad8:
            data = data + bytes(8 - len(data))
        events.append((t, seq[0], m.frame_id + 0x10 * sensor, data))
        seq[0] += 1

    exp = {"units": [], "vehicle_updates": 0, "frames": 0}
    for s, q in enumerate(quality):
        obj = s in objects
        u = {"sensor_id": s, "cycles": 0, "detections": 0, "quality_frames": 0, "object_frames": 0,
             "state_frames": 0, "version_frames": 0, "send_quality": q, "object_mode": obj}
        phase = rng.uniform(0.0, a.cycle)
        t = phase
        k = 0
        while t < a.seconds:
            n = rng.choice([0, 3, 17, 25, 40]) if k % 7 else 0  # every seventh cycle empty
            if obj:
                emit(T0 + t, msg["Obj_0_Status"], s, {"Obj_NofObjects": n, "Obj_MeasCounter": k % 65536,
                                                      "Obj_InterfaceVersion": 1})
                for i in range(n):
                    emit(T0 + t + FRAME * (i + 1), msg["Obj_1_General"], s, {
                        "Obj_ID": i, "Obj_DistLong": round(rng.uniform(1, 60) / 0.2) * 0.2,
                        "Obj_DistLat": round(rng.uniform(-20, 20) / 0.2) * 0.2, "Obj_VrelLong": -2.0,
                        "Obj_VrelLat": 0.0, "Obj_DynProp": 1, "Obj_RCS": 5.0})
                u["object_frames"] += 1 + n
            else:
                near = min(n, rng.randint(0, n))
                emit(T0 + t, msg["Cluster_0_Status"], s, {
                    "Cluster_NofClustersNear": near, "Cluster_NofClustersFar": n - near,
                    "Cluster_MeasCounter": k % 65536, "Cluster_InterfaceVersion": 1})
                g0, q0 = (n, 0) if (q and a.quality_first) else (0, n)
                for i in range(n):
                    emit(T0 + t + FRAME * (g0 + i + 1), msg["Cluster_1_General"], s, {
                        "Cluster_ID": i, "Cluster_DistLong": round(rng.uniform(0.4, 60) / 0.2) * 0.2,
                        "Cluster_DistLat": round((rng.uniform(-20, 20) + 102.3) / 0.2) * 0.2 - 102.3,
                        "Cluster_VrelLong": -2.0, "Cluster_VrelLat": 0.25, "Cluster_DynProp": 1,
                        "Cluster_RCS": rng.choice([-10.0, 0.0, 12.5])})
                if q:
                    for i in range(n):
                        emit(T0 + t + FRAME * (q0 + i + 1), msg["Cluster_2_Quality"], s, {
                            "Cluster_ID": i, "Cluster_DistLong_rms": 12, "Cluster_DistLat_rms": 9,
                            "Cluster_VrelLong_rms": 5, "Cluster_VrelLat_rms": 6, "Cluster_Pdh0": 1,
                            "Cluster_InvalidState": 0, "Cluster_AmbigState": 3})
                    u["quality_frames"] += n
                u["cycles"] += 1
                u["detections"] += n
            k += 1
            t += a.cycle
        if not a.no_state:
            ts = phase + 0.5 * a.cycle
            while ts < a.seconds:
                emit(T0 + ts, msg["RadarState"], s, {
                    "RadarState_NVMwriteStatus": 0, "RadarState_NVMReadStatus": 1,
                    "RadarState_MaxDistanceCfg": 196, "RadarState_Persistent_Error": 0,
                    "RadarState_Interference": 0, "RadarState_Temperature_Error": 0,
                    "RadarState_Temporary_Error": 0, "RadarState_Voltage_Error": 0,
                    "RadarState_RadarPowerCfg": 0, "RadarState_SensorID": s, "RadarState_SortIndex": 1,
                    "RadarState_CtrlRelayCfg": 0, "RadarState_OutputTypeCfg": 1 if obj else 2,
                    "RadarState_SendQualityCfg": q, "RadarState_SendExtInfoCfg": 0,
                    "RadarState_MotionRxState": 0, "RadarState_RCS_Threshold": 0})
                emit(T0 + ts + FRAME, msg["VersionID"], s, {
                    "Version_MajorRelease": 2, "Version_MinorRelease": 3, "Version_PatchLevel": 4,
                    "Version_ExtendedRange": 0, "Version_CountryCode": 0})
                u["state_frames"] += 1
                u["version_frames"] += 1
                ts += 1.0
        exp["units"].append(u)
    # The vehicle: one update every 20 ms, sent to every sensor id.
    t = 0.0101
    while t < a.seconds:
        v = 2.0 + 0.5 * rng.random()
        w = round(rng.uniform(-20, 20) / 0.01) * 0.01
        for j, s in enumerate(vehicle_ids):
            tj = T0 + t + 2 * FRAME * j
            emit(tj, msg["SpeedInformation"], s, {"RadarDevice_SpeedDirection": 1,
                                                  "RadarDevice_Speed": round(v / 0.02) * 0.02})
            emit(tj + FRAME, msg["YawRateInformation"], s, {"RadarDevice_YawRate": w})
        exp["vehicle_updates"] += 1
        t += 0.02
    exp["vehicle_copies"] = len(vehicle_ids)
    events.sort()
    exp["frames"] = len(events)
    with open(a.out, "w") as f:
        for t, _, ident, data in events:
            us = int(round(t * 1e6))
            f.write("(%010d.%06d) can0 %03X#%s\n" % (us // 1000000, us % 1000000, ident, data.hex().upper()))
    with open(a.expected, "w") as f:
        json.dump(exp, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
