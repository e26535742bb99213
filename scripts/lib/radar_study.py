"""The DDAF / SLAM hyperparameter study behind radar_slam_study (Optuna), run
through radar_batch's Dask engine.

A trial's settings run on every (scenario, seed) recording; each run is scored
against the defaults' run on the same recording (every term is a ratio to the
defaults' figure, so the defaults score 1.0 on every recording), and the trial's
score is its WORST recording.
"""
import csv
import json
import math
import os
import shutil
import socket
import subprocess
import time

import radar_batch as rb

# ------------------------------------------------------------ search space


class Param:
    """One hyperparameter: its --set key, its range, and how it is read from the tools."""

    def __init__(self, name, key, kind, low=None, high=None, choices=None, log=False, doc="", low_of=None):
        self.name, self.key, self.kind = name, key, kind
        self.low, self.high, self.choices, self.log, self.doc = low, high, choices, log, doc
        self.low_of = low_of  # values so far -> a tighter lower bound (a constraint between parameters)

    def suggest(self, trial, default, values=None):
        if self.kind == "float" and self.low_of is not None and values:
            lo = max(self.low, self.low_of(values))
            return trial.suggest_float(self.name, min(lo, self.high), self.high, log=self.log)
        if self.kind == "int":
            lo, hi = min(self.low, int(default)), max(self.high, int(default))
            return trial.suggest_int(self.name, lo, hi, log=self.log)
        if self.kind == "float":
            lo, hi = min(self.low, float(default)), max(self.high, float(default))
            return trial.suggest_float(self.name, lo, hi, log=self.log)
        choices = list(self.choices)
        if default not in choices:
            choices = sorted(choices + [default])
        return trial.suggest_categorical(self.name, choices)

    def setting(self, value):
        if self.kind == "int":
            return "%s=%d" % (self.key, int(value))
        return "%s=%s" % (self.key, repr(float(value)) if isinstance(value, float) else value)


def divisors_of_360(lo, hi):
    """Sector widths in [lo, hi] deg that divide 360 into a whole number of beams (0.5 deg steps)."""
    out = []
    for k in range(int(round(lo * 2)), int(round(hi * 2)) + 1):
        w = k / 2.0
        if w > 0 and abs(360.0 / w - round(360.0 / w)) < 1e-9:
            out.append(w)
    return out


# DDAF bins a sector into at most this many radial bins (src/ddaf/scan_converter.cpp
# rejects more); bin_length is drawn at or above max_range / MAX_BINS. Should the
# limit change, an out-of-range setting still just fails its runs (score PENALTY).
MAX_BINS = 32

NRD = "ini.NodeRegistrationDeciderParameters."
ERD = "ini.EdgeRegistrationDeciderParameters."
SPACE = [
    # DDAF (thesis §4.4.2): buffer size in clouds (whatever the radar cycle is), max range,
    # radial bin length, sector width (must divide 360), least number of detections in a bin.
    Param("buffer_size", "ddaf.buffer_size", "int", 4, 40, doc="clouds aggregated"),
    Param("max_range", "ddaf.max_range", "float", 6.0, 20.0, doc="m"),
    Param("bin_length", "ddaf.bin_length", "float", 0.2, 1.0, doc="m",
          low_of=lambda v: v["max_range"] / MAX_BINS if "max_range" in v else 0.0),
    Param("angular_resolution", "ddaf.angular_resolution", "cat", choices=divisors_of_360(1.0, 6.0), doc="deg"),
    Param("lnib", "ddaf.lnib", "int", 1, 8, doc="detections"),
    # The SLAM's gates (config/graphslam.ini): scan-matching acceptance in node registration,
    # loop-closure prior gate, consistency and support.
    Param("nrd_gate_xy_abs", NRD + "gate_xy_abs", "float", 0.05, 0.5, doc="m"),
    Param("nrd_gate_yaw_abs_deg", NRD + "gate_yaw_abs_deg", "float", 0.5, 6.0, doc="deg"),
    Param("nrd_min_inlier_fraction", NRD + "min_inlier_fraction", "float", 0.2, 0.7),
    Param("erd_gate_xy", ERD + "gate_xy", "float", 0.5, 5.0, doc="m"),
    Param("erd_consistency_xy", ERD + "consistency_xy", "float", 0.1, 0.8, doc="m"),
    Param("erd_min_support", ERD + "min_support", "int", 1, 4),
    Param("erd_min_inlier_fraction", ERD + "min_inlier_fraction", "float", 0.3, 0.8),
]
DDAF_SUMMARY = {"buffer_size": "buffer_size", "max_range": "max_range_m", "bin_length": "bin_length_m",
                "angular_resolution": "angular_resolution_deg", "lnib": "lnib"}


def space(names=None):
    if not names:
        return list(SPACE)
    by = {p.name: p for p in SPACE}
    bad = [n for n in names if n not in by]
    if bad:
        raise rb.BatchError("--params %s: unknown (known: %s)" % (",".join(bad), ",".join(by)))
    return [by[n] for n in names]


def defaults_from_tools(baseline_summary, ini_path, params):
    """The shipped defaults: DDAF's from a default run's summary.json, the gates from graphslam.ini."""
    ini = rb.read_ini_keys(ini_path)
    d = {}
    for p in params:
        if p.key.startswith("ddaf."):
            v = baseline_summary["ddaf"][DDAF_SUMMARY[p.name]]
        else:
            _, sec, key = p.key.split(".")
            v = float(ini[sec][key])
        if p.kind == "int":
            v = int(round(float(v)))
        else:
            v = float(v)
        d[p.name] = v
    return d


def settings_of(params, values):
    """--set list of one trial."""
    return [p.setting(values[p.name]) for p in params if p.name in values]


# ---------------------------------------------------------------- scoring

# (metric, how it enters: "low" = smaller is better, "high" = larger is better, floor)
TERMS = [("ate_raw", "low", 0.01), ("ate_aligned", "low", 0.01), ("precision", "high", 0.01),
         ("recall", "high", 0.01), ("chamfer", "low", 0.01), ("ghosts_in_map", "low", 0.001)]
PENALTY = 10.0  # a failed run, and the cap of one ratio


def run_loss(m, ref):
    """Mean over TERMS of the run's figure against the defaults' on the same
    recording (error over the defaults' error, with a floor; 1 - precision etc.
    for the shares that should be high), each ratio capped at PENALTY."""
    if m is None or m.get("status") != "ok":
        return PENALTY
    ratios = []
    for name, sense, floor in TERMS:
        x, r = m.get(name), ref.get(name)
        if x is None or r is None:
            continue
        if sense == "high":
            x, r = 1.0 - x, 1.0 - r
        ratios.append(min(PENALTY, (x + floor) / (r + floor)))
    return sum(ratios) / len(ratios) if ratios else PENALTY


def trial_score(runs, reference):
    """(worst loss, the recording it was on, CPU seconds per second of data)."""
    worst, where = -1.0, None
    cpu = data = 0.0
    for name, m in runs.items():
        loss = run_loss(m, reference.get(name, {}))
        if loss > worst:
            worst, where = loss, name
        cpu += m.get("cpu_s") or 0.0
        data += m.get("data_s") or 0.0
    return worst, where, (cpu / data if data > 0 else float("nan"))


# ------------------------------------------------------------- recordings

def sim_job(spec):
    """simulate_garage for one (scenario, seed) into spec['dir'] unless there already."""
    bag = os.path.join(spec["dir"], spec["scenario"] + ".bag")
    res = {"name": spec["name"], "bag": bag, "status": "failed", "reason": ""}
    try:
        if os.path.isfile(bag) and os.path.isfile(bag[:-4] + ".gt.tum"):
            res["status"] = "ok"
            return res
        cmd = [os.path.join(spec["bin_dir"], "simulate_garage"), "--scenario", spec["scenario"],
               "--laps", str(spec["laps"]), "--seed", str(spec["seed"]), "--out", spec["dir"]]
        if spec.get("speed"):
            cmd += ["--speed", str(spec["speed"])]
        p = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
        if p.returncode != 0:
            res["reason"] = (p.stderr.strip().splitlines() or ["simulate_garage: exit %d" % p.returncode])[-1]
            return res
        cd = os.path.join(spec["dir"], spec["scenario"] + ".candump")
        if os.path.exists(cd):
            os.remove(cd)  # the bag holds what the runs need
        res["status"] = "ok"
    except Exception as e:
        res["reason"] = "%s: %s" % (type(e).__name__, e)
    return res


def recordings(data_dir, scenarios, seeds, laps, speed, bin_dir, engine):
    """{name: bag} for every scenario x seed, simulated once into data_dir."""
    specs = []
    for s in scenarios:
        for seed in seeds:
            name = "%s-seed%d" % (s, seed)
            d = os.path.join(data_dir, "%s-seed%d-laps%d%s" % (s, seed, laps, "-v%g" % speed if speed else ""))
            os.makedirs(d, exist_ok=True)
            specs.append({"name": name, "scenario": s, "seed": seed, "laps": laps, "speed": speed,
                          "dir": d, "bin_dir": bin_dir})
    out = {}
    for _, r in engine.map_unordered(sim_job, specs):
        if r["status"] != "ok":
            raise rb.BatchError("simulate_garage %s: %s" % (r["name"], r["reason"]))
        out[r["name"]] = r["bag"]
    return {sp["name"]: out[sp["name"]] for sp in specs}


# ------------------------------------------------------------------ trials

def trial_jobs(run_dir, bags, fixed_sets, settings, bin_dir, timeout=None):
    offline, ini = rb.parse_settings(list(fixed_sets) + list(settings))
    # evaluate in the worker's Python: each recording's labelled detections are read once per worker
    return [rb.make_job(bag, run_dir, name, offline, ini, bin_dir, timeout=timeout, evaluate_in_worker=True)
            for name, bag in bags.items()]


def compact(res):
    keep = rb.ACCURACY + ["status", "reason", "cpu_s", "data_s", "offline_wall_s"]
    return {k: res.get(k) for k in keep if res.get(k) is not None}


def run_settings(engine, run_dir, bags, fixed_sets, settings, bin_dir, timeout=None):
    """{recording: compact result} of one setting on every recording (blocking)."""
    jobs = trial_jobs(run_dir, bags, fixed_sets, settings, bin_dir, timeout)
    results = rb.run_batch(jobs, engine)
    return {j["name"]: compact(r) for j, r in zip(jobs, results)}


class Study:
    """Optuna study in storage, resumable, its trials on an rb.Engine."""

    def __init__(self, out_dir, storage, name, params, bags, fixed_sets, bin_dir, multi, seed, log,
                 keep_runs=False, timeout=None):
        import optuna
        self.optuna = optuna
        self.out, self.params, self.bags, self.fixed = out_dir, params, bags, list(fixed_sets)
        self.bin_dir, self.multi, self.log, self.keep_runs, self.timeout = bin_dir, multi, log, keep_runs, timeout
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        import warnings
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        directions = ["minimize", "minimize"] if multi else ["minimize"]
        try:
            self.study = optuna.create_study(storage=storage, study_name=name, directions=directions,
                                             load_if_exists=True)
        except ValueError as e:  # e.g. an existing study with other directions
            raise rb.BatchError("study %s in %s: %s" % (name, storage, str(e).splitlines()[0]))
        except Exception as e:
            raise rb.BatchError("--storage %s: %s" % (storage, str(e).splitlines()[0]))
        if len(self.study.directions) != len(directions):
            raise rb.BatchError("study %s: stored with %d objective(s); run it with%s --multi-objective" % (
                name, len(self.study.directions), "" if len(self.study.directions) == 2 else "out"))
        # A fresh sampler seed per session: a resumed study must not draw the first session's points again.
        n = len(self.study.get_trials(deepcopy=False))
        self.study.sampler = optuna.samplers.TPESampler(seed=seed + n, constant_liar=True)

    # -- bookkeeping
    def attr(self, key, default=None):
        return self.study.user_attrs.get(key, default)

    def finished(self):
        S = self.optuna.trial.TrialState
        return [t for t in self.study.get_trials(deepcopy=False) if t.state == S.COMPLETE]

    def recover_stale(self):
        """Trials left RUNNING by a session of this host that died: failed, their parameters queued again."""
        S = self.optuna.trial.TrialState
        host = socket.gethostname()
        n = 0
        for t in self.study.get_trials(deepcopy=False, states=(S.RUNNING,)):
            owner = t.user_attrs.get("owner", {})
            if owner.get("host") != host or _alive(owner.get("pid")):
                continue
            self.study._storage.set_trial_state_values(t._trial_id, S.FAIL)
            n += 1
            if not t.params:  # killed before its parameters were drawn: nothing to run again
                continue
            attrs = {"retry_of": t.number}
            if t.user_attrs.get("is_defaults"):
                attrs["is_defaults"] = True
            self.study.enqueue_trial(t.params, user_attrs=attrs)  # parameters not drawn yet are sampled
        if n:
            self.log("%d trial(s) left running by an interrupted session: marked failed, queued again" % n)

    def baseline(self, engine):
        """The defaults on every recording (the reference every trial is scored against)."""
        ref = self.attr("reference")
        if ref is not None and set(ref) == set(self.bags):
            return ref, self.attr("defaults")
        ref = run_settings(engine, os.path.join(self.out, "runs", "defaults"), self.bags, self.fixed, [], self.bin_dir,
                           self.timeout)
        bad = {k: v.get("reason") for k, v in ref.items() if v.get("status") != "ok"}
        if bad:
            raise rb.BatchError("the defaults fail on %s" % "; ".join("%s: %s" % kv for kv in bad.items()))
        summary = json.load(open(os.path.join(self.out, "runs", "defaults", next(iter(self.bags)), "summary.json")))
        defaults = defaults_from_tools(summary, rb.base_ini(rb.parse_settings(self.fixed)[0]), self.params)
        self.study.set_user_attr("reference", ref)
        self.study.set_user_attr("defaults", defaults)
        self.study.set_user_attr("recordings", sorted(self.bags))
        return ref, defaults

    # -- the loop
    def optimize(self, engine, n_total, reference, defaults, progress=None):
        """Runs trials until the study has n_total finished ones; `engine.workers()` trials in flight."""
        self.recover_stale()
        if not any(t.user_attrs.get("is_defaults") for t in self.study.get_trials(deepcopy=False)):
            self.study.enqueue_trial(defaults, user_attrs={"is_defaults": True})
        in_flight = max(1, engine.workers())
        pending = []  # (trial, jobs, futures, t0)
        done_now = 0
        while True:
            n_done = len(self.finished())
            while len(pending) < in_flight and n_done + len(pending) < n_total:
                trial = self.study.ask()
                trial.set_user_attr("owner", {"host": socket.gethostname(), "pid": os.getpid()})
                values = {}
                for p in self.params:
                    values[p.name] = p.suggest(trial, defaults[p.name], values)
                run_dir = os.path.join(self.out, "runs", "trial_%05d" % trial.number)
                jobs = trial_jobs(run_dir, self.bags, self.fixed, settings_of(self.params, values), self.bin_dir,
                                  self.timeout)
                pending.append((trial, jobs, [engine.submit(rb.run_job, j) for j in jobs], time.time()))
            if not pending:
                break
            _wait_any([f for _, _, fs, _ in pending for f in fs])
            still = []
            for trial, jobs, futs, t0 in pending:
                if not all(f.done() for f in futs):
                    still.append((trial, jobs, futs, t0))
                    continue
                runs = {}
                for j, f in zip(jobs, futs):
                    try:
                        runs[j["name"]] = compact(f.result())
                    except Exception as e:
                        runs[j["name"]] = {"status": "failed", "reason": "dask: %s" % e}
                worst, where, cpu = trial_score(runs, reference)
                trial.set_user_attr("runs", runs)
                trial.set_user_attr("worst_recording", where)
                trial.set_user_attr("cpu_per_data_s", cpu)
                trial.set_user_attr("seconds", time.time() - t0)
                failed = [k for k, v in runs.items() if v.get("status") != "ok"]
                if failed:
                    trial.set_user_attr("failed_runs", {k: runs[k].get("reason") for k in failed})
                self.study.tell(trial, [worst, cpu] if self.multi else worst)
                if not self.keep_runs:
                    shutil.rmtree(os.path.join(self.out, "runs", "trial_%05d" % trial.number), ignore_errors=True)
                done_now += 1
                if progress:
                    progress(trial.number, worst, where, cpu, failed)
            pending = still
        return done_now

    # -- held-out check
    def holdout(self, engine, bags, candidates):
        """{label: {recording: result}} of each candidate setting (and the defaults) on held-out recordings."""
        out = {}
        for label, values in candidates.items():
            d = os.path.join(self.out, "holdout", label)
            out[label] = run_settings(engine, d, bags, self.fixed, settings_of(self.params, values), self.bin_dir,
                                      self.timeout)
        return out


def _alive(pid):
    if not pid:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _wait_any(futs):
    if all(f.done() for f in futs):
        return
    from distributed import wait
    dask_futs = [f for f in futs if not isinstance(f, rb._Done)]
    wait(dask_futs, return_when="FIRST_COMPLETED")


# ------------------------------------------------------------------ report

def _values(t):
    return list(t.values) if t.values is not None else [t.value]


def importances(study, params, multi):
    """({param: importance}, method): Optuna's fANOVA when it can run, else the
    absolute Spearman rank correlation with the score (normalised), named as such."""
    import numpy as np
    trials = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    names = [p.name for p in params]
    try:
        import optuna.importance
        # Over the parameters every trial drew from the same distribution (bin_length's lower
        # bound follows max_range, so Optuna leaves it out of the common search space).
        imp = dict(optuna.importance.get_param_importances(study, target=(lambda t: t.values[0])))
        left = [n for n in names if n not in imp]
        return imp, "Optuna fANOVA (optuna.importance.get_param_importances)%s" % (
            "; not assessed (range depends on another parameter): %s" % ", ".join(left) if left else "")
    except Exception as e:  # no scikit-learn, too few trials, a single value, ...
        why = "%s: %s" % (type(e).__name__, str(e).splitlines()[0] if str(e) else "")
    if len(trials) < 3:
        return {}, "unavailable (%s; fewer than 3 trials for the rank-correlation fallback)" % why
    y = np.array([_values(t)[0] for t in trials])
    ry = np.argsort(np.argsort(y)).astype(float)
    out = {}
    for n in names:
        x = np.array([float(t.params.get(n, np.nan)) for t in trials])
        if np.isnan(x).any() or np.ptp(x) == 0:
            out[n] = 0.0
            continue
        rx = np.argsort(np.argsort(x)).astype(float)
        c = np.corrcoef(rx, ry)[0, 1]
        out[n] = 0.0 if math.isnan(c) else abs(c)
    s = sum(out.values()) or 1.0
    return ({k: v / s for k, v in sorted(out.items(), key=lambda kv: -kv[1])},
            "|Spearman rank correlation| with the score, normalised (optuna.importance unavailable: %s)" % why)


def pareto(study, multi):
    trials = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    if multi:
        return sorted(study.best_trials, key=lambda t: t.values[0])
    return sorted(trials, key=lambda t: t.value)[:1]


def landscape_figure(trials, param, path, title, default=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    xs = np.array([float(t.params[param]) for t in trials if param in t.params])
    ys = np.array([_values(t)[0] for t in trials if param in t.params])
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    ax.scatter(xs, ys, s=14, alpha=0.6, label="trials")
    ux = np.unique(xs)
    if len(ux) <= 40:  # integer / categorical: best per value, as the thesis's buffer-size figure
        best = [ys[xs == u].min() for u in ux]
        ax.plot(ux, best, "-o", color="C3", ms=3, label="best at this value")
    if default is not None:
        ax.axvline(float(default), color="k", ls="--", lw=1, label="default (%g)" % float(default))
    ax.axhline(1.0, color="gray", ls=":", lw=1)
    ax.set_xlabel(param)
    ax.set_ylabel("score: worst recording / defaults")
    ax.set_title(title, fontsize=10)
    ax.set_ylim(0, min(max(2.0, float(np.percentile(ys, 90)) * 1.1), 10.5) if len(ys) else 2.0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def pareto_figure(trials, front, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    ax.scatter([t.values[1] for t in trials], [t.values[0] for t in trials], s=12, alpha=0.5, label="trials")
    f = sorted(front, key=lambda t: t.values[1])
    ax.plot([t.values[1] for t in f], [t.values[0] for t in f], "-o", color="C3", ms=4, label="Pareto front")
    ax.set_xlabel("CPU seconds per second of data (radar_slam_offline)")
    ax.set_ylabel("score (worst recording, lower is better)")
    ax.set_ylim(0, 3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_report(study, params, multi, out_dir, holdout=None, meta=None):
    """report/report.md, trials.csv, pareto.csv and the PNGs; returns the report's path."""
    rep = os.path.join(out_dir, "report")
    os.makedirs(rep, exist_ok=True)
    trials = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    defaults = study.user_attrs.get("defaults", {})
    names = [p.name for p in params]
    with open(os.path.join(rep, "trials.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["number", "score"] + (["cpu_per_data_s"] if multi else []) + ["worst_recording"] + names)
        for t in trials:
            w.writerow([t.number] + ["%.5f" % v for v in _values(t)] + [t.user_attrs.get("worst_recording")] +
                       [t.params.get(n) for n in names])
    front = pareto(study, multi) if trials else []
    with open(os.path.join(rep, "pareto.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["number", "score"] + (["cpu_per_data_s"] if multi else []) + names)
        for t in front:
            w.writerow([t.number] + ["%.5f" % v for v in _values(t)] + [t.params.get(n) for n in names])
    figs = []
    if trials:
        for p, title in (("buffer_size", "DDAF buffer size (clouds)"), ("lnib", "DDAF LNIB")):
            if p in names:
                fn = "landscape_%s.png" % p
                landscape_figure(trials, p, os.path.join(rep, fn), "Score against %s, %d trials" % (title, len(trials)),
                                 defaults.get(p))
                figs.append(fn)
        for p in names:
            if p not in ("buffer_size", "lnib"):
                fn = "landscape_%s.png" % p
                landscape_figure(trials, p, os.path.join(rep, fn), "Score against %s" % p, defaults.get(p))
        if multi:
            pareto_figure(trials, front, os.path.join(rep, "pareto.png"))
            figs.append("pareto.png")
    imp, method = importances(study, params, multi) if trials else ({}, "no trials")
    base = next((t for t in trials if t.user_attrs.get("is_defaults")), None)
    md = ["# DDAF / SLAM hyperparameter study `%s`" % study.study_name, ""]
    if meta:
        md += ["- %s: %s" % (k, v) for k, v in meta.items()]
    for i, ses in enumerate(study.user_attrs.get("sessions", [])):
        md.append("- session %d: %d trials in %.0f s on %s, ended %s" % (i + 1, ses["trials"], ses["seconds"],
                                                                      ses["engine"], ses["ended"]))
    md += ["- finished trials: %d (score = worst recording's mean ratio to the defaults' figures; defaults = 1.0)"
           % len(trials), ""]
    if base is not None:
        md += ["Defaults (trial %d): score %s" % (base.number, ", ".join("%.4f" % v for v in _values(base))), ""]
    md += ["## %s" % ("Pareto front (score against CPU per data second)" if multi else "Best trial"), "",
           "| trial | score |%s %s |" % (" CPU s / data s |" if multi else "", " | ".join(names)),
           "|---|---|%s%s" % ("---|" if multi else "", "---|" * len(names))]
    for t in front[:20]:
        v = _values(t)
        md.append("| %d | %.4f |%s %s |" % (t.number, v[0], " %.4f |" % v[1] if multi else "",
                                             " | ".join(_fmt_param(t.params.get(n)) for n in names)))
    md.append("| defaults | 1 |%s %s |" % (" |" if multi else "", " | ".join(_fmt_param(defaults.get(n)) for n in names)))
    md += ["", "## Parameter importances", "", "Method: %s." % method, "", "| parameter | importance |", "|---|---|"]
    for k, v in imp.items():
        md.append("| %s | %.3f |" % (k, v))
    if holdout:
        md += ["", "## Held-out recordings", ""] + holdout_table(holdout)
    md += ["", "## Figures", ""] + ["![%s](%s)" % (f, f) for f in figs]
    path = os.path.join(rep, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(md) + "\n")
    return path


def _fmt_param(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.3g" % v
    return str(v)


def holdout_summary(results):
    """{label: {metric: mean over recordings, 'worst_loss': ..., 'mean_loss': ...}} against 'defaults'."""
    ref = results["defaults"]
    out = {}
    for label, runs in results.items():
        losses = [run_loss(runs[k], ref[k]) for k in runs]
        row = {"worst_loss": max(losses), "mean_loss": sum(losses) / len(losses),
               "failed": sum(1 for r in runs.values() if r.get("status") != "ok")}
        for name, _, _ in TERMS:
            xs = [r.get(name) for r in runs.values() if r.get(name) is not None]
            row[name] = sum(xs) / len(xs) if xs else None
        out[label] = row
    return out


def holdout_table(results):
    s = holdout_summary(results)
    cols = ["worst_loss", "mean_loss"] + [n for n, _, _ in TERMS] + ["failed"]
    md = ["| setting | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for label, row in s.items():
        md.append("| %s | %s |" % (label, " | ".join("" if row[c] is None else ("%.4f" % row[c] if isinstance(row[c], float)
                                                                               else str(row[c])) for c in cols)))
    md += ["", "Recordings: %s. Means over recordings; losses against the defaults on the same recordings." %
           ", ".join(sorted(next(iter(results.values())).keys()))]
    return md
