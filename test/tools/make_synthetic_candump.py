#!/usr/bin/env python3
"""Writes test/data/aggregator_synthetic.candump with cantools (an encoder we
did not write): 3 s of the four units at 20 Hz, phase offsets 0 / 12.5 / 25 /
37.5 ms, three detections each at exactly representable sensor positions, and
speed / yaw-rate frames at 50 Hz. The aggregator rostest checks what the node
makes of it.

usage: make_synthetic_candump.py DBC OUT.candump
"""
import sys

import cantools

T0 = 1700000000.0
TARGETS = [(4.0, -1.1, 10.0), (6.0, 0.1, 0.0), (8.0, 1.1, -5.5)]  # x, y (m), rcs (dBsm)


def line(t, can_id, data):
    sec = int(t)
    usec = int(round((t - sec) * 1e6))
    if usec == 1000000:
        sec, usec = sec + 1, 0
    return "(%010d.%06d) can0 %03X#%s" % (sec, usec, can_id, data.hex().upper())


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    db = cantools.database.load_file(sys.argv[1])
    status = db.get_message_by_name("Cluster_0_Status")
    general = db.get_message_by_name("Cluster_1_General")
    speed = db.get_message_by_name("SpeedInformation")
    yaw = db.get_message_by_name("YawRateInformation")
    events = []
    for k in range(60):
        for s in range(4):
            t = T0 + 0.05 * k + 0.0125 * s
            events.append((t, status.frame_id + 0x10 * s, status.encode(
                {"Cluster_NofClustersNear": 3, "Cluster_NofClustersFar": 0,
                 "Cluster_MeasCounter": k, "Cluster_InterfaceVersion": 1})))
            for i, (x, y, rcs) in enumerate(TARGETS):
                events.append((t + 0.0003 * (i + 1), general.frame_id + 0x10 * s, general.encode(
                    {"Cluster_ID": i, "Cluster_DistLong": x, "Cluster_DistLat": y,
                     "Cluster_VrelLong": -2.0, "Cluster_VrelLat": 0.0,
                     "Cluster_DynProp": 1, "Cluster_RCS": rcs})))
    for k in range(150):
        t = T0 + 0.02 * k + 0.001
        events.append((t, speed.frame_id, speed.encode(
            {"RadarDevice_SpeedDirection": 1, "RadarDevice_Speed": 2.0})))
        events.append((t + 0.0002, yaw.frame_id, yaw.encode({"RadarDevice_YawRate": 5.73})))
    events.sort(key=lambda e: e[0])
    with open(sys.argv[2], "w") as f:
        for t, i, d in events:
            f.write(line(t, i, d) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
