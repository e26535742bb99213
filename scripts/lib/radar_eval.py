"""Metrics of radar_slam's evaluator: TUM trajectories, ATE/RPE, map metrics.

Kept free of ROS so the evaluator runs anywhere numpy (and scipy) run.
"""
import math
import os

import numpy as np


class EvalError(Exception):
    pass


# ------------------------------------------------------------------ files

def read_tum(path):
    """Returns (t[N], xyz[N,3], quat[N,4] as x y z w), sorted by time."""
    rows = []
    try:
        f = open(path)
    except OSError as e:
        raise EvalError("%s: cannot open (%s)" % (path, e.strerror))
    lines = []
    with f:
        n = 0
        try:
            for n, line in enumerate(f, 1):
                if "\0" in line:
                    raise EvalError("%s:%d: not a text file (NUL byte)" % (path, n))
                s = line.strip()
                if not s or s.startswith("#"):
                    continue
                parts = s.replace(",", " ").split()
                if len(parts) != 8:
                    raise EvalError("%s:%d: expected 8 columns (t x y z qx qy qz qw), got %d" % (path, n, len(parts)))
                try:
                    vals = [float(v) for v in parts]
                except ValueError:
                    raise EvalError("%s:%d: not a number" % (path, n))
                if not all(math.isfinite(v) for v in vals):
                    raise EvalError("%s:%d: NaN or Inf" % (path, n))
                rows.append(vals)
                lines.append(n)
        except UnicodeDecodeError:
            raise EvalError("%s:%d: not a text file (not UTF-8)" % (path, n + 1))
    if len(rows) < 2:
        raise EvalError("%s: fewer than 2 poses" % path)
    a = np.array(rows)
    order = np.argsort(a[:, 0], kind="stable")
    a = a[order]
    same = np.nonzero(np.diff(a[:, 0]) == 0)[0]
    if len(same):
        i = int(same[0])
        raise EvalError("%s:%d: timestamp %.6f repeats line %d (%d repeated stamps; poses must have distinct times)"
                        % (path, max(lines[order[i]], lines[order[i + 1]]), a[i, 0],
                           min(lines[order[i]], lines[order[i + 1]]), len(same)))
    return a[:, 0], a[:, 1:4], a[:, 4:8]


def refuse_input_as_output(path, inputs, option="--out"):
    """Raises EvalError when `path` is one of `inputs` (the same file by inode:
    the same name, another path to it, a symlink or a hard link)."""
    if not os.path.exists(path):
        return
    for i in inputs:
        if i and os.path.exists(i) and os.path.samefile(i, path):
            raise EvalError("%s %s: is an input (%s); write the output to another file" % (option, path, i))


def refuse_shared_outputs(outputs):
    """Raises EvalError "--B PATH: is also the --A output" when two of the (option, path) outputs are one
    file: the same path however spelt (its directory resolved), or the same existing file. None or empty
    paths (outputs not asked for) are skipped."""
    def key(path):
        d, name = os.path.split(os.path.normpath(path))
        return os.path.join(os.path.realpath(d or "."), name)
    seen = []
    for option, path in outputs:
        if not path:
            continue
        for o, p in seen:
            if key(p) == key(path) or (os.path.exists(p) and os.path.exists(path) and os.path.samefile(p, path)):
                raise EvalError("%s %s: is also the %s output" % (option, path, o))
        seen.append((option, path))


def _write_atomically(path, write, inputs, option):
    """Writes through write(f) under a temporary name, renamed into place: an
    unwritable path is one line and a failed write leaves no half file."""
    refuse_input_as_output(path, inputs, option)
    tmp = "%s.%d.part" % (path, os.getpid())
    try:
        with open(tmp, "w") as f:
            write(f)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise EvalError("%s: cannot write (%s)" % (path, e.strerror))


def write_json(path, obj, inputs=(), option="--out", indent=2):
    """A JSON report, refused when `path` is one of `inputs`, written atomically."""
    import json
    _write_atomically(path, lambda f: (json.dump(obj, f, indent=indent), f.write("\n")), inputs, option)


def write_tum(path, t, xyz, quat, inputs=(), option="--out"):
    def rows(f):
        for i in range(len(t)):
            f.write("%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n" % (t[i], *xyz[i], *quat[i]))
    _write_atomically(path, rows, inputs, option)


def yaw_of(quat):
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def read_map(path):
    """map_server YAML + PGM -> dict(occ bool[H,W] (row 0 = top), resolution, origin)."""
    import yaml
    try:
        with open(path) as f:
            meta = yaml.safe_load(f)
    except OSError as e:
        raise EvalError("%s: cannot open (%s)" % (path, e.strerror))
    except yaml.YAMLError as e:
        raise EvalError("%s: YAML error (%s)" % (path, str(e).replace("\n", " ")))
    except UnicodeDecodeError:
        raise EvalError("%s: not a text file (not UTF-8)" % path)
    if not isinstance(meta, dict):
        raise EvalError("%s: not a map_server YAML mapping" % path)
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise EvalError("%s: field '%s' missing" % (path, key))
    img_path = meta["image"]
    if not os.path.isabs(img_path):
        img_path = os.path.join(os.path.dirname(os.path.abspath(path)), img_path)
    pix = read_pgm(img_path)
    negate = int(meta.get("negate", 0))
    occ_th = float(meta.get("occupied_thresh", 0.65))
    p = pix.astype(float) / 255.0
    occupancy = p if negate else (1.0 - p)
    origin = [float(v) for v in meta["origin"]]
    if len(origin) < 2:
        raise EvalError("%s: field 'origin' needs [x, y, yaw]" % path)
    if len(origin) > 2 and abs(origin[2]) > 1e-9:
        raise EvalError("%s: field 'origin': rotated maps are not supported" % path)
    return {"occ": occupancy > occ_th, "resolution": float(meta["resolution"]), "origin": origin[:2], "path": path}


def read_pgm(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise EvalError("%s: cannot open (%s)" % (path, e.strerror))
    # Header: magic, width, height, maxval, with comments.
    tokens = []
    i = 0
    while len(tokens) < 4:
        while i < len(data) and data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while i < len(data) and data[i:i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while j < len(data) and not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j])
        i = j
    if tokens[0] != b"P5":
        raise EvalError("%s: not a binary PGM (P5)" % path)
    w, h, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    if maxval > 255:
        raise EvalError("%s: 16-bit PGM not supported" % path)
    i += 1
    px = np.frombuffer(data[i:i + w * h], dtype=np.uint8)
    if px.size != w * h:
        raise EvalError("%s: truncated image" % path)
    return px.reshape(h, w)


def surface(occ):
    """Occupied cells with a free 4-neighbour: the surfaces a sensor can see
    (the inside of a solid car or column is not map content)."""
    pad = np.pad(occ, 1, constant_values=False)
    inner = pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    return occ & ~inner


def occupied_points(m, surface_only=False):
    """Centres of the occupied cells in metres (x, y)."""
    rows, cols = np.nonzero(surface(m["occ"]) if surface_only else m["occ"])
    h = m["occ"].shape[0]
    r = m["resolution"]
    x = m["origin"][0] + (cols + 0.5) * r
    y = m["origin"][1] + (h - 1 - rows + 0.5) * r
    return np.column_stack([x, y])


# ------------------------------------------------------------ trajectories

def associate(t_ref, t_est, max_diff):
    """Nearest-timestamp association as evo's sync.associate_trajectories:
    walks the shorter trajectory, matches each stamp to the closest one of the
    longer within max_diff. Returns index arrays (ref, est)."""
    ref_longer = len(t_ref) > len(t_est)
    short, long_ = (t_est, t_ref) if ref_longer else (t_ref, t_est)
    i_short, i_long = [], []
    for i, s in enumerate(short):
        if s < long_[0] - max_diff or s > long_[-1] + max_diff:
            continue
        j = int(np.searchsorted(long_, s, side="right"))
        if j >= len(long_):
            j = len(long_) - 1
        d_ub = long_[j] - s
        d_lb = s - long_[j - 1] if j > 0 else float("inf")
        if d_ub <= max_diff and d_ub < d_lb:
            best = j
        elif d_lb <= max_diff and d_lb <= d_ub:
            best = j - 1
        else:
            continue
        i_short.append(i)
        i_long.append(best)
    i_short, i_long = np.array(i_short, dtype=int), np.array(i_long, dtype=int)
    return (i_long, i_short) if ref_longer else (i_short, i_long)


def umeyama_se2(src, dst):
    """R (2x2), t (2) minimising sum |R src_i + t - dst_i|^2."""
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    cov = (dst - mu_d).T @ (src - mu_s) / len(src)
    u, _, vt = np.linalg.svd(cov)
    s = np.eye(2)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[1, 1] = -1
    r = u @ s @ vt
    return r, mu_d - r @ mu_s


def se2(x, y, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.zeros((len(x), 3, 3))
    m[:, 0, 0], m[:, 0, 1], m[:, 0, 2] = c, -s, x
    m[:, 1, 0], m[:, 1, 1], m[:, 1, 2] = s, c, y
    m[:, 2, 2] = 1
    return m


def consecutive_pairs_by_path(xyz, delta):
    """evo's filter_pairs_by_path with all_pairs=False."""
    ids = [0]
    path = 0.0
    for i in range(1, len(xyz)):
        path += float(np.linalg.norm(xyz[i] - xyz[i - 1]))
        if path >= delta:
            ids.append(i)
            path = 0.0
    return list(zip(ids, ids[1:]))


def trajectory_metrics(gt, est, max_diff=0.01, rpe_deltas=(1.0, 10.0)):
    t_g, p_g, q_g = gt
    t_e, p_e, q_e = est
    ig, ie = associate(t_g, t_e, max_diff)
    if len(ig) < 3:
        raise EvalError("only %d poses associate within %.3f s: check the time stamps" % (len(ig), max_diff))
    pg, pe = p_g[ig][:, :2], p_e[ie][:, :2]
    raw = np.linalg.norm(pe - pg, axis=1)
    r, t = umeyama_se2(pe, pg)
    pe_al = (r @ pe.T).T + t
    al = np.linalg.norm(pe_al - pg, axis=1)

    def stats(e):
        return {"rmse": float(np.sqrt(np.mean(e ** 2))), "mean": float(np.mean(e)), "median": float(np.median(e)),
                "max": float(np.max(e)), "min": float(np.min(e))}

    out = {
        "associated": {"poses": int(len(ig)), "max_diff_s": max_diff, "gt_poses": int(len(t_g)), "est_poses": int(len(t_e))},
        "ate": {"poses": int(len(ig)), "raw_rmse": float(np.sqrt(np.mean(raw ** 2))),
                "aligned_rmse": float(np.sqrt(np.mean(al ** 2))), "raw": stats(raw), "aligned": stats(al),
                "alignment": {"yaw_deg": float(math.degrees(math.atan2(r[1, 0], r[0, 0]))),
                              "x": float(t[0]), "y": float(t[1])}},
        "ate_over_time": {"t": t_g[ig].tolist(), "raw": raw.tolist(), "aligned": al.tolist()},
        "rpe": {},
    }
    Tg = se2(p_g[ig][:, 0], p_g[ig][:, 1], yaw_of(q_g[ig]))
    Te = se2(p_e[ie][:, 0], p_e[ie][:, 1], yaw_of(q_e[ie]))
    for d in rpe_deltas:
        pairs = consecutive_pairs_by_path(p_e[ie], d)
        if not pairs:
            out["rpe"]["%g" % d] = {"pairs": 0, "rmse": float("nan"), "mean": float("nan"), "max": float("nan")}
            continue
        errs, angs = [], []
        for i, j in pairs:
            rel_g = np.linalg.inv(Tg[i]) @ Tg[j]
            rel_e = np.linalg.inv(Te[i]) @ Te[j]
            e = np.linalg.inv(rel_g) @ rel_e
            errs.append(math.hypot(e[0, 2], e[1, 2]))
            angs.append(abs(math.degrees(math.atan2(e[1, 0], e[0, 0]))))
        errs = np.array(errs)
        out["rpe"]["%g" % d] = {"pairs": len(pairs), "rmse": float(np.sqrt(np.mean(errs ** 2))),
                                "mean": float(np.mean(errs)), "max": float(np.max(errs)),
                                "rot_rmse_deg": float(np.sqrt(np.mean(np.array(angs) ** 2)))}
    return out


# --------------------------------------------------------------------- maps

def nearest_distances(a, b):
    """For each point of a, the distance to the nearest point of b."""
    if len(b) == 0:
        return np.full(len(a), np.inf)
    try:
        from scipy.spatial import cKDTree
        return cKDTree(b).query(a)[0]
    except ImportError:  # plain numpy, in chunks
        out = np.empty(len(a))
        for k in range(0, len(a), 2048):
            d = a[k:k + 2048, None, :] - b[None, :, :]
            out[k:k + 2048] = np.sqrt((d ** 2).sum(axis=2)).min(axis=1)
        return out


def map_metrics(slam_map, floorplan, tolerance=0.2, floorplan_cells="surface"):
    """Precision: share of the map's occupied cells within `tolerance` of the
    floor plan; recall: share of the floor plan's cells (its surfaces by
    default, or all occupied cells) within `tolerance` of the map."""
    a = occupied_points(slam_map)
    b_all = occupied_points(floorplan)
    b = occupied_points(floorplan, surface_only=(floorplan_cells == "surface"))
    if len(a) == 0:
        raise EvalError("%s: the map has no occupied cells" % slam_map["path"])
    if len(b) == 0:
        raise EvalError("%s: the floor plan has no occupied cells" % floorplan["path"])
    da = nearest_distances(a, b_all)  # a map cell is right when it lies on anything occupied
    db = nearest_distances(b, a)      # a surface is found when a map cell lies near it
    return {"tolerance_m": tolerance, "floorplan_cells": floorplan_cells,
            "occupied_map_cells": int(len(a)), "floorplan_reference_cells": int(len(b)),
            "precision": float(np.mean(da <= tolerance)), "recall": float(np.mean(db <= tolerance)),
            "chamfer": float(0.5 * (da.mean() + db.mean())),
            "mean_map_to_floorplan": float(da.mean()), "mean_floorplan_to_map": float(db.mean())}


# ---------------------------------------------------------- ghost survival

def detections_with_labels(bag_path, labels_path):
    """(t, x, y in base_link, class) of every radar/points detection, joined
    with the simulator's labels (stamp = header.stamp + t to the microsecond,
    unit, rank among the unit's points in the cloud)."""
    import gzip
    import rosbag
    lab = {}
    opener = gzip.open if labels_path.endswith(".gz") else open
    try:
        with opener(labels_path, "rt") as f:
            header = next(f).rstrip("\n").split(",")
            ci = {c: header.index(c) for c in ("stamp", "unit", "id", "class")}
            for line in f:
                v = line.rstrip("\n").split(",")
                lab[(int(round(float(v[ci["stamp"]]) * 1e6)), int(v[ci["unit"]]), int(v[ci["id"]]))] = v[ci["class"]]
    except (OSError, StopIteration, ValueError, KeyError) as e:
        raise EvalError("%s: unreadable labels (%s)" % (labels_path, e))
    ts, xs, ys, cls = [], [], [], []
    try:
        bag = rosbag.Bag(bag_path)
    except Exception as e:  # rosbag raises several types
        raise EvalError("%s: cannot read bag (%s)" % (bag_path, e))
    for _, m, _ in bag.read_messages(topics=["radar/points"]):
        if m.width == 0:
            continue
        off = {f.name: f.offset for f in m.fields}
        dt = np.dtype({"names": ["x", "y", "t", "unit"], "formats": ["<f4", "<f4", "<f4", "u1"],
                       "offsets": [off["x"], off["y"], off["t"], off["unit"]], "itemsize": m.point_step})
        arr = np.frombuffer(bytes(m.data), dtype=dt, count=m.width)
        stamp = m.header.stamp.to_sec()
        rank = {}
        for p in arr:
            t = stamp + float(p["t"])
            key = (int(round(t * 1e6)), int(p["unit"]))
            k = rank.get(key, 0)
            rank[key] = k + 1
            ts.append(t)
            xs.append(float(p["x"]))
            ys.append(float(p["y"]))
            cls.append(lab.get((key[0], key[1], k), ""))
    return np.array(ts), np.array(xs), np.array(ys), np.array(cls)


def ghost_survival_in_map(slam_map, gt, bag_path, labels_path):
    """Per truth class, the share of detections whose true position (ground
    truth pose at their time) falls in an occupied cell of the SLAM map."""
    t, x, y, cls = detections_with_labels(bag_path, labels_path)
    ts, xyz, q = gt
    yaw = np.unwrap(yaw_of(q))
    keep = (t >= ts[0]) & (t <= ts[-1])
    t, x, y, cls = t[keep], x[keep], y[keep], cls[keep]
    px, py, pyaw = np.interp(t, ts, xyz[:, 0]), np.interp(t, ts, xyz[:, 1]), np.interp(t, ts, yaw)
    wx = px + np.cos(pyaw) * x - np.sin(pyaw) * y
    wy = py + np.sin(pyaw) * x + np.cos(pyaw) * y
    occ = slam_map["occ"]
    h, w = occ.shape
    r = slam_map["resolution"]
    col = np.floor((wx - slam_map["origin"][0]) / r).astype(int)
    row = h - 1 - np.floor((wy - slam_map["origin"][1]) / r).astype(int)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    hit = np.zeros(len(t), dtype=bool)
    hit[inside] = occ[row[inside], col[inside]]
    out = {}
    for c in sorted(set(cls) - {""}):
        sel = cls == c
        out[c] = {"detections": int(sel.sum()), "in_occupied_cells": float(hit[sel].mean())}
    ghosts = np.isin(cls, ["multibounce", "mirror", "clutter"])
    if ghosts.any():
        out["all_ghosts_and_clutter"] = {"detections": int(ghosts.sum()), "in_occupied_cells": float(hit[ghosts].mean())}
    out["unlabelled"] = int((cls == "").sum())
    return out
