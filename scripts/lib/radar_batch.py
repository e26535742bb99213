"""Runs radar_slam_offline (+ evaluate when ground truth is beside the bag)
on many bags, on Dask distributed: the engine behind radar_slam_batch and
radar_slam_study.

A run is a plain dict (a "job") that a worker turns into a result dict with
run_job(); nothing in here raises out of run_job: a failure is a result with
status "failed" and a one-line reason.
"""
import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
PACKAGE = os.path.dirname(SCRIPTS)

# Columns of the results table, in order (metrics missing for a run are left empty).
COLUMNS = ["bag", "status", "ate_raw", "ate_aligned", "rpe_1m", "precision", "recall", "chamfer",
           "ghosts_in_map", "ghosts_in_scans", "scans", "nodes", "loop_closures", "data_s", "offline_wall_s",
           "cpu_s", "reason"]
# The figures a run's accuracy is made of (equal between two runs of the same inputs).
ACCURACY = ["ate_raw", "ate_aligned", "rpe_1m", "precision", "recall", "chamfer", "ghosts_in_map",
            "ghosts_in_scans", "scans", "nodes", "loop_closures"]
GHOST_CLASSES = ("multibounce", "mirror", "clutter")


class BatchError(Exception):
    """Bad input: the message is one line naming the file or option."""


# ------------------------------------------------------------------ inputs

def ground_truth_beside(bag):
    """The simulator's files next to NAME.bag: NAME.gt.tum, NAME.floorplan.yaml,
    NAME.labels.csv or NAME.labels.csv.gz (each None when absent)."""
    stem = bag[:-4] if bag.endswith(".bag") else bag
    def first(*names):
        return next((n for n in names if os.path.isfile(n)), None)
    return {"gt": first(stem + ".gt.tum"), "floorplan": first(stem + ".floorplan.yaml"),
            "labels": first(stem + ".labels.csv", stem + ".labels.csv.gz")}


def expand_inputs(paths):
    """Bag files in the order given; a directory stands for its *.bag files (sorted)."""
    bags, dirs = [], []
    for p in paths:
        if os.path.isdir(p):
            found = sorted(os.path.join(p, f) for f in os.listdir(p) if f.endswith(".bag"))
            if not found:
                raise BatchError("%s: directory holds no .bag file" % p)
            dirs.append(os.path.abspath(p))
            bags += found
        elif os.path.isfile(p):
            bags.append(p)
        elif os.path.exists(p):
            raise BatchError("%s: not a regular file" % p)
        else:
            raise BatchError("%s: no such file" % p)
    bags = [os.path.abspath(b) for b in bags]
    seen = set()
    unique = []
    for b in bags:
        if b not in seen:
            seen.add(b)
            unique.append(b)
    return unique, dirs


def check_out_dir(out, bags, dirs):
    """The output directory may not be an input, nor inside an input directory."""
    o = os.path.realpath(out)
    for b in bags:
        if o == os.path.realpath(b):
            raise BatchError("--out %s: is an input bag" % out)
    for d in dirs:
        r = os.path.realpath(d)
        if o == r:
            raise BatchError("--out %s: is the input directory %s" % (out, d))
        if o.startswith(r + os.sep):
            raise BatchError("--out %s: is inside the input directory %s" % (out, d))
    if os.path.exists(out) and not os.path.isdir(out):
        raise BatchError("--out %s: exists and is not a directory" % out)


def run_names(bags):
    """One output folder name per bag: the bag's name without .bag; when two bags
    share a name, NAME@DIR (the folder it is in), or NAME-HASH (of its path)
    should that not tell them apart either."""
    base = [os.path.basename(b)[:-4] if b.endswith(".bag") else os.path.basename(b) for b in bags]
    names = [n if base.count(n) == 1 else "%s@%s" % (n, os.path.basename(os.path.dirname(b)))
             for b, n in zip(bags, base)]
    return [n if names.count(n) == 1 else "%s-%s" % (base[i], hashlib.sha1(bags[i].encode()).hexdigest()[:6])
            for i, n in enumerate(names)]


# ---------------------------------------------------------------- settings

def parse_settings(sets):
    """--set k=v strings -> (offline --set list, ini overrides {section: {key: value}}).

    ddaf.KEY and slam.KEY go to radar_slam_offline as they are; ini.SECTION.KEY
    changes one key of the SLAM's graphslam.ini (a copy is written per run)."""
    offline, ini = [], {}
    for kv in sets:
        if "=" not in kv:
            raise BatchError("--set %s: needs key=value" % kv)
        key, value = kv.split("=", 1)
        if not value:
            raise BatchError("--set %s: empty value" % kv)
        if key.startswith(("ddaf.", "slam.")) and len(key) > 5:
            offline.append(kv)
        elif key.startswith("ini."):
            parts = key.split(".")
            if len(parts) != 3 or not all(parts):
                raise BatchError("--set %s: ini keys are ini.SECTION.KEY" % kv)
            ini.setdefault(parts[1], {})[parts[2]] = value
        else:
            raise BatchError("--set %s: unknown prefix (ddaf., slam. or ini.)" % kv)
    return offline, ini


def base_ini(offline_sets):
    """The graphslam.ini the runs start from: slam.ini_file if set, else the package's."""
    for kv in offline_sets:
        k, v = kv.split("=", 1)
        if k == "slam.ini_file":
            return os.path.abspath(v)
    return os.path.join(PACKAGE, "config", "graphslam.ini")


def read_ini_keys(path):
    """{section: {key: value}} of an MRPT .ini file."""
    try:
        lines = open(path).read().splitlines()
    except OSError as e:
        raise BatchError("%s: cannot read (%s)" % (path, e.strerror))
    keys, sec = {}, None
    for line in lines:
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            sec = s[1:-1]
            keys.setdefault(sec, {})
        elif sec is not None and "=" in s and not s.startswith(("#", ";")):
            k, v = s.split("=", 1)
            keys[sec][k.strip()] = v.strip()
    return keys


def check_ini_overrides(path, ini):
    keys = read_ini_keys(path)
    for sec, kv in ini.items():
        if sec not in keys:
            raise BatchError("--set ini.%s: %s has no section [%s]" % (sec, path, sec))
        for k in kv:
            if k not in keys[sec]:
                raise BatchError("--set ini.%s.%s: [%s] of %s has no key %s" % (sec, k, sec, path, k))


def write_ini(src, dst, ini):
    """src with the keys of `ini` replaced, to dst."""
    out, sec = [], None
    for line in open(src).read().splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            sec = s[1:-1]
        elif sec in ini and "=" in s and not s.startswith(("#", ";")):
            k = s.split("=", 1)[0].strip()
            if k in ini[sec]:
                line = "%s = %s" % (k, ini[sec][k])
        out.append(line)
    tmp = dst + ".part"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, dst)


# -------------------------------------------------------------------- tools

def find_bin_dir(explicit=None):
    """devel/lib/radar_slam (or an install's lib/radar_slam): --bin-dir, then
    $RADAR_SLAM_BIN, then the CMAKE_PREFIX_PATH that ROS's setup.bash sets."""
    cands = [explicit] if explicit else []
    if os.environ.get("RADAR_SLAM_BIN"):
        cands.append(os.environ["RADAR_SLAM_BIN"])
    for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        if p:
            cands.append(os.path.join(p, "lib", "radar_slam"))
    for c in cands:
        if c and os.access(os.path.join(c, "radar_slam_offline"), os.X_OK):
            return os.path.abspath(c)
    if explicit:
        raise BatchError("--bin-dir %s: holds no radar_slam_offline" % explicit)
    raise BatchError("radar_slam_offline not found: source the workspace's devel/setup.bash or pass --bin-dir")


def file_stamp(path, content=False):
    """What a file's identity is taken to be: size and mtime, or its SHA-256."""
    if path is None:
        return None
    st = os.stat(path)
    if not content:
        return [os.path.abspath(path), st.st_size, st.st_mtime_ns]
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return [os.path.abspath(path), st.st_size, h.hexdigest()]


def make_job(bag, out_dir, name, offline_sets, ini, bin_dir, converter_labels=True, content_hash=False,
             evaluate_gt=True, timeout=None, evaluate_in_worker=False):
    """The job for one bag; its 'key' changes when an input, a setting or a tool changes.

    evaluate runs as its own process (the batch: a worker only waits on the tools, so the
    workers can be threads), or with evaluate_in_worker inside the worker's Python with the
    bag's labelled detections cached (the study: it scores the same recordings again and
    again). Both give the same report (tested), so the key does not depend on it."""
    truth = ground_truth_beside(bag) if evaluate_gt else {"gt": None, "floorplan": None, "labels": None}
    ini_src = base_ini(offline_sets)
    job = {"name": name, "bag": bag, "out": os.path.join(out_dir, name), "sets": list(offline_sets),
           "ini": ini, "ini_src": ini_src, "bin_dir": bin_dir, "evaluate": os.path.join(SCRIPTS, "evaluate"),
           "gt": truth["gt"], "floorplan": truth["floorplan"], "labels": truth["labels"] if converter_labels else None,
           "timeout": timeout, "evaluate_in_worker": bool(evaluate_in_worker)}
    ident = {"bag": file_stamp(bag, content_hash), "gt": file_stamp(job["gt"], content_hash),
             "floorplan": file_stamp(job["floorplan"], content_hash),
             "labels": file_stamp(job["labels"], content_hash), "sets": job["sets"], "ini": ini,
             "ini_src": file_stamp(ini_src, True),
             "tools": [file_stamp(os.path.join(bin_dir, "radar_slam_offline")), file_stamp(job["evaluate"], True),
                       file_stamp(os.path.join(HERE, "radar_eval.py"), True)]}
    job["key"] = hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()
    return job


# --------------------------------------------------------------------- runs

def _run_tool(cmd, log_path, timeout=None):
    """Runs cmd with stdout+stderr to log_path; returns (exit code, CPU seconds of the child)."""
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        timer = None
        if timeout:
            timer = threading.Timer(timeout, p.kill)
            timer.start()
        try:
            _, status, ru = os.wait4(p.pid, 0)
        finally:
            if timer:
                timer.cancel()
        p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, ru.ru_utime + ru.ru_stime


def _last_line(path):
    try:
        lines = [l.strip() for l in open(path, errors="replace").read().splitlines() if l.strip()]
    except OSError:
        return ""
    # radar_slam_offline's progress bar uses \r on a terminal only; keep the last message.
    return lines[-1].split("\r")[-1] if lines else ""


def _evaluate_module(path):
    """scripts/evaluate loaded as a module, once per process (kept in sys.modules,
    which survives Dask pickling this module by value), with the bag's labelled
    detections cached: a worker scores many runs of the same recording and
    reading them from the bag is most of evaluate's time. The figures are the
    same as the command's (tested)."""
    import importlib.machinery
    import importlib.util
    name = "radar_slam_evaluate_tool"
    mod = sys.modules.get(name)
    if mod is not None and getattr(mod, "_batch_path", None) == path:
        return mod
    loader = importlib.machinery.SourceFileLoader(name, path)
    spec = importlib.util.spec_from_loader(name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    ev = mod.ev
    read = ev.detections_with_labels
    cache = {}

    def cached(bag_path, labels_path):
        key = (tuple(file_stamp(bag_path)), tuple(file_stamp(labels_path)))
        if key not in cache:
            if len(cache) >= 16:
                cache.pop(next(iter(cache)))
            cache[key] = read(bag_path, labels_path)
        return cache[key]

    ev.detections_with_labels = cached
    mod._batch_path = path
    mod._batch_lock = threading.Lock()
    sys.modules[name] = mod
    return mod


def evaluate_in_process(path, argv, log_path):
    """evaluate's main(argv) in this process, its output to log_path; its exit status.
    stdout and stderr are the process's: one in-process evaluate at a time (the lock lives
    on the loaded module, not in this one, which Dask may pickle by value; worker processes
    of one thread each, as the study's, never wait on it)."""
    import contextlib
    mod = _evaluate_module(path)
    with mod._batch_lock, open(log_path, "w") as log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        try:
            return mod.main(argv)
        except SystemExit as e:  # argparse
            return e.code if isinstance(e.code, int) else 2


def metrics_of(summary, report):
    """The flat figures of one run from summary.json (radar_slam_offline) and
    report.json (evaluate; None without ground truth)."""
    m = {}
    slam = summary.get("slam", {})
    m["scans"] = summary.get("scans")
    m["nodes"] = slam.get("nodes")
    m["loop_closures"] = slam.get("loop_closures")
    m["data_s"] = summary.get("data_time_s")
    m["offline_wall_s"] = summary.get("wall_time_s")
    labels = summary.get("labels")
    if labels:
        conv = "reached_scans_" + ("standard" if summary.get("converter") == "closest" else "ddaf")
        n = sum(labels["by_class"].get(c, 0) for c in GHOST_CLASSES)
        r = sum(labels.get(conv, {}).get(c, 0) for c in GHOST_CLASSES)
        m["ghosts_in_scans"] = r / n if n else None
    if report:
        m["ate_raw"] = report["ate"]["raw_rmse"]
        m["ate_aligned"] = report["ate"]["aligned_rmse"]
        rpe = report.get("rpe", {}).get("1")
        m["rpe_1m"] = rpe["rmse"] if rpe else None
        if "map" in report:
            m["precision"] = report["map"]["precision"]
            m["recall"] = report["map"]["recall"]
            m["chamfer"] = report["map"]["chamfer"]
        g = report.get("ghosts_in_map", {}).get("all_ghosts_and_clutter")
        if g:
            m["ghosts_in_map"] = g["in_occupied_cells"]
    return m


def _write_json(path, obj):
    tmp = path + ".part"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=True)
    os.replace(tmp, path)


def done_result(job):
    """The stored result of a job already done with the same key, or None."""
    try:
        with open(os.path.join(job["out"], "batch.json")) as f:
            stamp = json.load(f)
    except (OSError, ValueError):
        return None
    if stamp.get("key") != job["key"] or stamp.get("result", {}).get("status") != "ok":
        return None
    return stamp["result"]


def run_job(job):
    """radar_slam_offline (+ evaluate) for one job; never raises."""
    t0 = time.time()
    res = {"bag": job["bag"], "name": job["name"], "status": "failed", "reason": "", "cpu_s": 0.0}
    try:
        os.makedirs(job["out"], exist_ok=True)
        stale = os.path.join(job["out"], "batch.json")
        if os.path.exists(stale):
            os.remove(stale)
        cmd = [os.path.join(job["bin_dir"], "radar_slam_offline"), "--bag", job["bag"], "--out", job["out"]]
        sets = list(job["sets"])
        if job["ini"]:
            ini_path = os.path.join(job["out"], "graphslam.ini")
            write_ini(job["ini_src"], ini_path, job["ini"])
            sets = [s for s in sets if not s.startswith("slam.ini_file=")] + ["slam.ini_file=" + ini_path]
        for s in sets:
            cmd += ["--set", s]
        if job["labels"]:
            cmd += ["--labels", job["labels"]]
        rc, cpu = _run_tool(cmd, os.path.join(job["out"], "offline.log"), job.get("timeout"))
        res["cpu_s"] = cpu
        if rc != 0:
            why = "killed after %g s" % job["timeout"] if rc == -signal.SIGKILL and job.get("timeout") else \
                _last_line(os.path.join(job["out"], "offline.log")) or "exit status %d" % rc
            res["reason"] = "radar_slam_offline: " + why if not why.startswith("radar_slam_offline") else why
            return res
        with open(os.path.join(job["out"], "summary.json")) as f:
            summary = json.load(f)
        report = None
        if job["gt"]:
            argv = ["--gt", job["gt"], "--est", os.path.join(job["out"], "trajectory.tum"),
                    "--out", os.path.join(job["out"], "report.json")]
            if job["floorplan"]:
                argv += ["--map", os.path.join(job["out"], "map.yaml"), "--floorplan", job["floorplan"]]
                if job["labels"]:
                    argv += ["--bag", job["bag"], "--labels", job["labels"]]
            ev_log = os.path.join(job["out"], "evaluate.log")
            if job.get("evaluate_in_worker"):
                rc = evaluate_in_process(job["evaluate"], argv, ev_log)
            else:
                rc, _ = _run_tool([sys.executable, job["evaluate"]] + argv, ev_log, job.get("timeout"))
            if rc != 0:
                res["reason"] = "evaluate: killed after %g s" % job["timeout"] if (
                    rc == -signal.SIGKILL and job.get("timeout")) else \
                    _last_line(ev_log) or "evaluate: exit status %d" % rc
                return res
            with open(os.path.join(job["out"], "report.json")) as f:
                report = json.load(f)
        res.update(metrics_of(summary, report))
        res["status"] = "ok"
    except Exception as e:  # a worker reports, it does not die
        res["reason"] = "%s: %s" % (type(e).__name__, str(e).splitlines()[0] if str(e) else "")
    finally:
        res["wall_s"] = time.time() - t0
        if res["status"] == "ok":
            try:
                _write_json(os.path.join(job["out"], "batch.json"), {"key": job["key"], "job": job, "result": res})
            except OSError as e:
                res["status"], res["reason"] = "failed", "%s: cannot write batch.json (%s)" % (job["out"], e.strerror)
    return res


# ------------------------------------------------------------------- engine

class Engine:
    """Where jobs run: a Dask LocalCluster of `workers` workers of one thread
    each, a running Dask scheduler (`scheduler` = tcp://HOST:PORT), or, with
    workers=0 and no scheduler, in this process one after another.

    The LocalCluster's workers are processes (processes=True: jobs that run
    Python work in the worker, as the study's evaluate), or threads of this
    process (processes=False: jobs that only wait on the tools' processes, as
    the batch's; the cluster is up in a fraction of the time, and nothing
    waits on the GIL)."""

    def __init__(self, workers=None, scheduler=None, processes=True):
        self.client = self.cluster = None
        self.processes = bool(processes)
        if scheduler:
            from distributed import Client
            try:
                self.client = Client(scheduler, timeout=10)
            except Exception as e:
                raise BatchError("--scheduler %s: cannot connect (%s)" % (scheduler, str(e).splitlines()[0]))
        elif workers:
            import logging
            import dask
            from distributed import Client, LocalCluster
            # The tools do the work; Dask's own sampling profiler (every 10 ms in each worker) and
            # event-loop tick (20 ms) only cost CPU the runs need on a small machine.
            dask.config.set({"distributed.worker.profile.interval": "1s", "distributed.worker.profile.cycle": "10s",
                             "distributed.admin.tick.interval": "1s"})
            # the workers import this module and radar_eval from here
            os.environ["PYTHONPATH"] = os.pathsep.join([HERE] + [p for p in os.environ.get("PYTHONPATH", "").split(
                os.pathsep) if p])
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                                        dashboard_address=None, silence_logs=logging.ERROR,
                                        # no dashboard; its HTTP server on any free port, not on 8787
                                        scheduler_kwargs={"dashboard_address": ":0"})
            self.client = Client(self.cluster)
        if scheduler:  # workers of a remote cluster need not have scripts/lib on their path
            try:
                import cloudpickle
                for name in (__name__, "radar_study"):
                    if name in sys.modules:
                        cloudpickle.register_pickle_by_value(sys.modules[name])
            except (ImportError, AttributeError, ValueError):
                pass

    def workers(self):
        if self.client is None:
            return 1
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def map_unordered(self, fn, items):
        """Yields (index, fn(item)) as they finish."""
        if self.client is None:
            for i, it in enumerate(items):
                yield i, fn(it)
            return
        from distributed import as_completed
        futs = {}
        for i, it in enumerate(items):
            f = self.client.submit(fn, it, pure=False)
            futs[f] = i
        for f in as_completed(list(futs)):
            i = futs[f]
            try:
                yield i, f.result()
            except Exception as e:  # the worker died or the task could not run
                yield i, {"status": "failed", "reason": "dask: %s: %s" % (type(e).__name__, e)}

    def submit(self, fn, item):
        """A future (Dask) or a finished result wrapper (in process)."""
        if self.client is None:
            return _Done(fn(item))
        return self.client.submit(fn, item, pure=False)

    def close(self):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class _Done:
    def __init__(self, value):
        self.value = value

    def done(self):
        return True

    def result(self):
        return self.value


class Progress:
    """A bar on a terminal, plain lines otherwise."""

    def __init__(self, total, prog, stream=sys.stderr):
        self.total, self.prog, self.stream = total, prog, stream
        self.tty = stream.isatty()
        self.n = self.failed = 0
        self.t0 = time.time()
        self.width = 30

    def update(self, name, result, skipped=False):
        self.n += 1
        ok = result.get("status") == "ok"
        self.failed += 0 if ok else 1
        el = time.time() - self.t0
        if self.tty:
            k = int(self.width * self.n / max(1, self.total) + 0.5)
            self.stream.write("\r%s: [%s%s] %d/%d, %d failed, %.0f s  %-30.30s" % (
                self.prog, "=" * k, " " * (self.width - k), self.n, self.total, self.failed, el, name))
            if self.n == self.total:
                self.stream.write("\n")
        else:
            what = "skipped (done before)" if skipped else ("ok" if ok else "FAILED: " + result.get("reason", ""))
            extra = ""
            if ok and result.get("ate_aligned") is not None:
                extra = ", ATE %.3f m raw %.3f m aligned" % (result["ate_raw"], result["ate_aligned"])
            self.stream.write("%s: [%d/%d] %s %s%s (%.1f s)\n" % (self.prog, self.n, self.total, name, what, extra, el))
        self.stream.flush()


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.4f" % v
    return str(v)


def write_tables(out_dir, results):
    """results.csv and results.md in out_dir, one row per bag."""
    rows = []
    for r in results:
        row = {c: r.get(c) for c in COLUMNS}
        row["bag"] = r.get("name") or os.path.basename(r.get("bag", ""))
        rows.append(row)
    tmp = os.path.join(out_dir, "results.csv.part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for row in rows:
            w.writerow([_fmt(row[c]) for c in COLUMNS])
    os.replace(tmp, os.path.join(out_dir, "results.csv"))
    md = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in rows:
        md.append("| " + " | ".join(_fmt(row[c]).replace("|", "\\|") for c in COLUMNS) + " |")
    tmp = os.path.join(out_dir, "results.md.part")
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, os.path.join(out_dir, "results.md"))


def run_batch(jobs, engine, progress=None, resume=True):
    """Results of every job, in job order; jobs already done (same key) are not run again."""
    results = [None] * len(jobs)
    todo = []
    for i, job in enumerate(jobs):
        prev = done_result(job) if resume else None
        if prev is not None:
            prev = dict(prev, skipped=True)
            results[i] = prev
            if progress:
                progress.update(job["name"], prev, skipped=True)
        else:
            todo.append(i)
    for k, res in engine.map_unordered(run_job, [jobs[i] for i in todo]):
        i = todo[k]
        res.setdefault("name", jobs[i]["name"])
        res.setdefault("bag", jobs[i]["bag"])
        res["skipped"] = False
        results[i] = res
        if progress:
            progress.update(jobs[i]["name"], res)
    return results
