"""radar_slam_batch and radar_slam_study on very short simulated recordings
(one lap each, made here by simulate_garage): Dask results equal a sequential
run, batches resume, failures stay per bag, and a study continues after an
interruption with its trial count and best value."""
import csv
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("RADAR_SLAM_SRC", os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.join(SRC, "scripts", "lib"))
import radar_batch as rb  # noqa: E402
import radar_study as rs  # noqa: E402

SCENARIOS = ["garage_cars1_reflectors_low", "garage_cars2_noreflectors", "garage_cars1_reflectors_tripod"]


def _tool(name, *args, **kw):
    env = dict(os.environ)
    return subprocess.run([sys.executable, os.path.join(SRC, "scripts", name)] + [str(a) for a in args],
                          capture_output=True, text=True, env=env, **kw)


@pytest.fixture(scope="session")
def bags(bin_dir, tmp_path_factory):
    """Three one-lap recordings with their ground truth (seed 2)."""
    d = tmp_path_factory.mktemp("bags")
    for s in SCENARIOS:
        subprocess.run([os.path.join(bin_dir, "simulate_garage"), "--scenario", s, "--laps", "1", "--seed", "2",
                        "--out", str(d)], check=True, capture_output=True)
        os.remove(str(d / (s + ".candump")))
    return [str(d / (s + ".bag")) for s in SCENARIOS]


def _table(out):
    with open(os.path.join(out, "results.csv")) as f:
        return {r["bag"]: r for r in csv.DictReader(f)}


def _batch_json(out, name):
    with open(os.path.join(out, name, "batch.json")) as f:
        return json.load(f)["result"]


# ------------------------------------------------------------------ batch

def test_batch_on_two_workers_equals_sequential(bags, bin_dir, tmp_path):
    par, seq = tmp_path / "par", tmp_path / "seq"
    r = _tool("radar_slam_batch", "--workers", 2, "--bin-dir", bin_dir, "--out", par, *bags)
    assert r.returncode == 0, r.stderr
    assert "LocalCluster of 2 workers" in r.stderr
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", seq, *bags)
    assert r.returncode == 0, r.stderr
    tp, ts = _table(par), _table(seq)
    assert sorted(tp) == sorted(SCENARIOS) == sorted(ts)
    for s in SCENARIOS:
        a, b = _batch_json(par, s), _batch_json(seq, s)
        assert a["status"] == b["status"] == "ok"
        for k in rb.ACCURACY:
            assert a[k] is not None, k
            assert a[k] == b[k], (s, k)
        # the figures are evaluate's and radar_slam_offline's, unchanged
        rep = json.load(open(os.path.join(par, s, "report.json")))
        summ = json.load(open(os.path.join(par, s, "summary.json")))
        assert a["ate_aligned"] == rep["ate"]["aligned_rmse"]
        assert a["chamfer"] == rep["map"]["chamfer"]
        assert a["ghosts_in_map"] == rep["ghosts_in_map"]["all_ghosts_and_clutter"]["in_occupied_cells"]
        assert a["loop_closures"] == summ["slam"]["loop_closures"]
        assert tp[s]["ate_raw"] == "%.4f" % a["ate_raw"]
        # the batch runs the evaluate command: its report is the command's, run here by hand
        stem = bags[SCENARIOS.index(s)][:-4]
        ref = tmp_path / ("%s.report.json" % s)
        r = _tool("evaluate", "--gt", stem + ".gt.tum", "--est", os.path.join(par, s, "trajectory.tum"),
                  "--map", os.path.join(par, s, "map.yaml"), "--floorplan", stem + ".floorplan.yaml",
                  "--bag", stem + ".bag", "--labels", stem + ".labels.csv", "--out", ref)
        assert r.returncode == 0, r.stderr
        assert json.load(open(ref)) == rep
    md = open(os.path.join(par, "results.md")).read().splitlines()
    assert md[0].startswith("| bag | status | ate_raw") and len(md) == 2 + len(SCENARIOS)


def test_evaluate_in_the_worker_equals_the_command(bags, bin_dir, tmp_path):
    """The study runs evaluate inside the worker's Python (the bag's detections cached
    across runs); the report is the command's (the batch's), twice in a row from the cache."""
    cmd_out, in_out = tmp_path / "cmd", tmp_path / "in"
    for out, in_worker in ((cmd_out, False), (in_out, True), (tmp_path / "again", True)):
        job = rb.make_job(bags[1], str(out), "run", [], {}, bin_dir, evaluate_in_worker=in_worker)
        assert job["evaluate_in_worker"] == in_worker
        res = rb.run_job(job)
        assert res["status"] == "ok", res["reason"]
        assert res["precision"] is not None and res["ghosts_in_map"] is not None
    # the key is the same either way: a batch resumes a study's run and the other way round
    assert rb.make_job(bags[1], "o", "run", [], {}, bin_dir)["key"] == \
        rb.make_job(bags[1], "o", "run", [], {}, bin_dir, evaluate_in_worker=True)["key"]
    ref = json.load(open(cmd_out / "run" / "report.json"))
    assert "ghosts_in_map" in ref and "map" in ref and ref["est"].startswith(str(cmd_out))

    def report(out):  # the figures; the file names it records are each run's own
        return json.loads(open(out / "run" / "report.json").read().replace(str(out), str(cmd_out)))
    assert report(in_out) == ref
    assert report(tmp_path / "again") == ref


def _free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_batch_on_a_running_scheduler_equals_sequential(bags, bin_dir, tmp_path):
    """--scheduler: dask-scheduler and a dask-worker of two processes started here, which
    do not have scripts/lib on their path (the jobs travel by value)."""
    port = _free_port()
    addr = "tcp://127.0.0.1:%d" % port
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, cwd=str(tmp_path), start_new_session=True)]
    try:
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nworkers", "2",
                                       "--nthreads", "1", "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, cwd=str(tmp_path), start_new_session=True))
        from distributed import Client
        with Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        r = _tool("radar_slam_batch", "--scheduler", addr, "--bin-dir", bin_dir, "--out", tmp_path / "remote", *bags[:2])
        assert r.returncode == 0, r.stderr
        assert "on %s (2 workers)" % addr in r.stderr
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", tmp_path / "seq", *bags[:2])
    assert r.returncode == 0, r.stderr
    for s in SCENARIOS[:2]:
        a, b = _batch_json(tmp_path / "remote", s), _batch_json(tmp_path / "seq", s)
        assert a["status"] == b["status"] == "ok"
        for k in rb.ACCURACY:
            assert a[k] is not None and a[k] == b[k], (s, k)


def test_batch_resumes_and_reruns_only_what_changed(bags, bin_dir, tmp_path):
    out = tmp_path / "out"
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", out, *bags[:2])
    assert r.returncode == 0, r.stderr
    first = {s: os.stat(os.path.join(out, s, "summary.json")).st_mtime_ns for s in SCENARIOS[:2]}
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", out, *bags[:2])
    assert r.returncode == 0, r.stderr
    assert "2 ok (2 skipped as done before)" in r.stdout
    assert all(os.stat(os.path.join(out, s, "summary.json")).st_mtime_ns == first[s] for s in first)
    # another setting is another run; a touched ground truth re-runs only its bag
    os.utime(bags[1][:-4] + ".gt.tum")
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", out, *bags[:2])
    assert "2 ok (1 skipped as done before)" in r.stdout, r.stdout
    assert os.stat(os.path.join(out, SCENARIOS[1], "summary.json")).st_mtime_ns != first[SCENARIOS[1]]
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", out, "--set", "ddaf.lnib=3",
              "--set", "ini.EdgeRegistrationDeciderParameters.min_support=1", bags[0])
    assert "1 ok (0 skipped as done before)" in r.stdout, r.stdout
    ini = open(os.path.join(out, SCENARIOS[0], "graphslam.ini")).read()
    assert "\nmin_support = 1\n" in ini and "\nmin_support = 2\n" not in ini
    assert json.load(open(os.path.join(out, SCENARIOS[0], "summary.json")))["ddaf"]["lnib"] == 3


def test_batch_failure_is_per_bag(bags, bin_dir, tmp_path):
    bad = tmp_path / "broken.bag"
    bad.write_text("not a bag\n")
    out = tmp_path / "out"
    r = _tool("radar_slam_batch", "--workers", 2, "--bin-dir", bin_dir, "--out", out, bad, bags[0])
    assert r.returncode == 1
    err = [l for l in r.stderr.splitlines() if l.startswith("radar_slam_batch: broken:")]
    assert len(err) == 1 and "broken.bag" in err[0], r.stderr
    t = _table(out)
    assert t["broken"]["status"] == "failed" and t[SCENARIOS[0]]["status"] == "ok"
    # an unknown ddaf key fails every bag with radar_slam_offline's reason, and nothing is marked done
    r = _tool("radar_slam_batch", "--sequential", "--bin-dir", bin_dir, "--out", tmp_path / "o2",
              "--set", "ddaf.nosuchkey=1", bags[0])
    assert r.returncode == 1 and "nosuchkey" in r.stderr.splitlines()[-1]
    assert not os.path.exists(os.path.join(tmp_path, "o2", SCENARIOS[0], "batch.json"))


@pytest.mark.parametrize("args,needle", [
    (["--out", "{t}/o", "{t}/missing.bag"], "missing.bag: no such file"),
    (["--out", "{d}", "{d}"], "is the input directory"),
    (["--out", "{d}/sub", "{d}"], "is inside the input directory"),
    (["--out", "{b}", "{b}"], "is an input bag"),
    (["--frobnicate", "--out", "{t}/o", "{b}"], "unrecognized arguments: --frobnicate"),
    (["--out", "{t}/o", "--set", "lnib=3", "{b}"], "--set lnib=3: unknown prefix"),
    (["--out", "{t}/o", "--set", "ini.EdgeRegistrationDeciderParameters.nokey=1", "{b}"], "has no key nokey"),
    (["--out", "{t}/o", "--workers", "0", "{b}"], "--workers must be at least 1"),
    (["--out", "{t}/o"], "no BAG given"),
    (["{b}"], "--out"),
])
def test_batch_bad_input_is_one_line(bags, bin_dir, tmp_path, args, needle):
    d = os.path.dirname(bags[0])
    args = [a.format(t=tmp_path, d=d, b=bags[0]) for a in args]
    before = sorted(os.listdir(d))
    r = _tool("radar_slam_batch", "--bin-dir", bin_dir, *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert sorted(os.listdir(d)) == before  # nothing written beside the bags
    assert not os.path.exists(tmp_path / "o")


def test_help():
    for tool in ("radar_slam_batch", "radar_slam_study"):
        r = _tool(tool, "--help")
        assert r.returncode == 0 and "usage:" in r.stdout and "--scheduler" in r.stdout


# ------------------------------------------------------------------ study

STUDY = ["--laps", "1", "--scenarios", "garage_cars1_reflectors_low,garage_cars2_noreflectors", "--seeds", "2"]
# the resume tests need not be several recordings: one of the two above (its recording is shared)
STUDY1 = ["--laps", "1", "--scenarios", "garage_cars2_noreflectors", "--seeds", "2"]


def _trials(db):
    import optuna
    s = optuna.load_study(study_name="ddaf", storage="sqlite:///" + str(db))
    return s, [t for t in s.trials if t.state.name == "COMPLETE"]


def _share_data(src_out, dst_out):
    """Reuse the simulated recordings of another study directory (they are deterministic)."""
    shutil.copytree(os.path.join(src_out, "data"), os.path.join(dst_out, "data"))


@pytest.fixture(scope="session")
def parallel_study(bin_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("study_par")
    r = _tool("radar_slam_study", "--out", out, "--n-trials", 4, "--workers", 2, "--bin-dir", bin_dir, *STUDY)
    assert r.returncode == 0, r.stderr
    return out


def test_study_on_two_workers_equals_sequential(parallel_study, bin_dir, tmp_path):
    seq = tmp_path / "seq"
    seq.mkdir()
    _share_data(parallel_study, seq)
    r = _tool("radar_slam_study", "--out", seq, "--n-trials", 4, "--sequential", "--bin-dir", bin_dir, *STUDY)
    assert r.returncode == 0, r.stderr
    _, a = _trials(parallel_study / "study.db")
    _, b = _trials(seq / "study.db")
    assert [t.number for t in a] == [0, 1, 2, 3] == [t.number for t in b]
    for ta, tb in zip(a, b):
        assert ta.params == tb.params
        assert ta.value == tb.value
        for rec, m in ta.user_attrs["runs"].items():
            for k in rb.ACCURACY:
                assert m.get(k) == tb.user_attrs["runs"][rec].get(k), (ta.number, rec, k)
    # trial 0 is the defaults, read from the tools, and reproduces the reference runs exactly
    assert a[0].user_attrs.get("is_defaults") and a[0].value == 1.0
    assert a[0].params["buffer_size"] == json.load(open(os.path.join(
        parallel_study, "runs", "defaults", "garage_cars1_reflectors_low-seed2", "summary.json")))["ddaf"]["buffer_size"]
    assert len({json.dumps(t.params, sort_keys=True) for t in a}) == 4


def test_study_report(parallel_study):
    rep = parallel_study / "report"
    for f in ("report.md", "trials.csv", "pareto.csv", "landscape_buffer_size.png", "landscape_lnib.png"):
        assert (rep / f).stat().st_size > 0, f
    assert open(rep / "landscape_lnib.png", "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    md = (rep / "report.md").read_text()
    assert "## Parameter importances" in md and "finished trials: 4" in md
    rows = list(csv.DictReader(open(rep / "trials.csv")))
    assert len(rows) == 4 and min(float(r["score"]) for r in rows) == float(
        list(csv.DictReader(open(rep / "pareto.csv")))[0]["score"])


def test_study_resumes_in_two_parts(parallel_study, bin_dir, tmp_path):
    out = tmp_path / "two"
    out.mkdir()
    _share_data(parallel_study, out)
    r = _tool("radar_slam_study", "--out", out, "--n-trials", 2, "--sequential", "--bin-dir", bin_dir, *STUDY1)
    assert r.returncode == 0, r.stderr
    _, first = _trials(out / "study.db")
    assert [t.number for t in first] == [0, 1]
    best1 = min(t.value for t in first)
    r = _tool("radar_slam_study", "--out", out, "--n-trials", 4, "--sequential", "--bin-dir", bin_dir,
              "--holdout-seeds", 3, *STUDY1)
    assert r.returncode == 0, r.stderr
    assert "has 2 finished trials, runs to 4" in r.stderr
    study, both = _trials(out / "study.db")
    assert [t.number for t in both] == [0, 1, 2, 3]
    assert [(t.params, t.value) for t in both[:2]] == [(t.params, t.value) for t in first]
    assert study.best_value == min(t.value for t in both) <= best1
    # the second session draws new points, not the first session's again
    assert len({json.dumps(t.params, sort_keys=True) for t in both}) == 4
    hold = study.user_attrs["holdout"]
    assert hold["seeds"] == [3] and "defaults" in hold["results"]
    assert sorted(hold["results"]["defaults"]) == ["garage_cars2_noreflectors-seed3"]
    assert "## Held-out recordings" in (out / "report" / "report.md").read_text()


def test_study_continues_after_being_killed(parallel_study, bin_dir, tmp_path):
    out = tmp_path / "killed"
    out.mkdir()
    _share_data(parallel_study, out)
    db = out / "study.db"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "radar_slam_study"), "--out", str(out), "--n-trials", "4",
           "--sequential", "--bin-dir", bin_dir] + STUDY1
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        n = 0
        deadline = time.time() + 300
        while n < 2 and p.poll() is None and time.time() < deadline:
            time.sleep(0.2)
            if db.exists():
                try:
                    with sqlite3.connect(str(db), timeout=5) as c:
                        n = c.execute("select count(*) from trials where state='COMPLETE'").fetchone()[0]
                except sqlite3.OperationalError:
                    n = 0
        assert p.poll() is None, "the study ended before it could be interrupted"
        os.killpg(p.pid, signal.SIGKILL)
    finally:
        p.wait()
    _, before = _trials(db)
    assert 2 <= len(before) < 4
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    study, after = _trials(db)
    assert len(after) == 4
    assert [(t.number, t.value) for t in after[:len(before)]] == [(t.number, t.value) for t in before]
    assert study.best_value == min(t.value for t in after)
    stale = [t for t in study.trials if t.state.name == "FAIL"]
    retried = [t for t in after if "retry_of" in t.user_attrs]
    # the trial that was running when the session died is failed and run again with the parameters it had
    # drawn (none when the kill came between ask and its first parameter: then it is only failed)
    assert len(retried) <= len(stale) <= 1
    for t in stale:
        assert "trial(s) left running by an interrupted session" in r.stderr
        assert len(retried) == (1 if t.params else 0)
    for t in retried:
        old = study.trials[t.user_attrs["retry_of"]]
        assert old.state.name == "FAIL" and old.params and old.params.items() <= t.params.items()


@pytest.mark.parametrize("args,needle", [
    (["--scenarios", "garage_nowhere"], "garage_nowhere: unknown scenario"),
    (["--seeds", "1,2", "--holdout-seeds", "2"], "overlaps --seeds"),
    (["--params", "buffer_size,warp"], "--params warp: unknown"),
    (["--seeds", "x"], "--seeds x: not a comma-separated list"),
    (["--n-trials", "0"], "--n-trials must be at least 1"),
])
def test_study_bad_input_is_one_line(bin_dir, tmp_path, args, needle):
    r = _tool("radar_slam_study", "--out", tmp_path / "s", "--sequential", "--bin-dir", bin_dir, *args)
    assert r.returncode in (1, 2)
    lines = [l for l in r.stderr.strip().splitlines() if "Warning" not in l and not l.startswith(" ")]
    assert len(lines) == 1 and needle in lines[0], r.stderr


# ------------------------------------------------------------ pieces

def test_run_names_are_unique_and_readable():
    names = rb.run_names(["/a/s1/x.bag", "/a/s2/x.bag", "/a/s1/y.bag", "/b/s1/y.bag", "/c/z.bag"])
    assert names[:2] == ["x@s1", "x@s2"] and names[4] == "z"
    assert names[2] != names[3] and names[2].startswith("y-") and len(set(names)) == 5


def test_sector_widths_divide_360():
    w = rs.divisors_of_360(1.0, 6.0)
    assert w == [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 4.5, 5.0, 6.0]
    assert all(abs(360 / x - round(360 / x)) < 1e-12 for x in w) and 3.5 not in w


def test_run_loss_against_the_defaults():
    ref = {"status": "ok", "ate_raw": 0.2, "ate_aligned": 0.1, "precision": 0.8, "recall": 0.7, "chamfer": 0.2,
           "ghosts_in_map": 0.01}
    assert rs.run_loss(ref, ref) == pytest.approx(1.0)
    better = dict(ref, ate_raw=0.1 - 0.005)  # (0.095 + 0.01) / (0.2 + 0.01) = 0.5 for one term of six
    assert rs.run_loss(better, ref) == pytest.approx((5 + 0.5) / 6)
    assert rs.run_loss(dict(ref, precision=0.9), ref) < 1.0 < rs.run_loss(dict(ref, recall=0.5), ref)
    assert rs.run_loss({"status": "failed"}, ref) == rs.PENALTY
    worst, where, _ = rs.trial_score({"a": ref, "b": dict(ref, chamfer=0.4)}, {"a": ref, "b": ref})
    assert where == "b" and worst > 1.0


def test_bin_length_respects_max_range():
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    st = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    p = {x.name: x for x in rs.SPACE}
    for _ in range(50):
        t = st.ask()
        v = {"max_range": p["max_range"].suggest(t, 12.0)}
        v["bin_length"] = p["bin_length"].suggest(t, 0.5, v)
        assert v["max_range"] / v["bin_length"] <= rs.MAX_BINS + 1e-9
        st.tell(t, 0.0)
