"""Seeded Monte-Carlo campaigns: every scenario on the same seeds, in parallel, with statistics.

    outcome = campaign.run(["station_keeping", "station_keeping_pid"], seeds=range(1, 33),
                           out="out/campaign", workers=2)

Seeds: every scenario runs on the same seeds `seed_start .. seed_start + n - 1` (default 1..n);
the seed replaces the file's own, and since every random stream (current, sensors, probability
gain) is spawned from it, seed k gives each scenario the same current and sensor noise. That
pairing is what makes the paired differences below tight.

Layout of `out`:
    <scenario>/seed_<k>/     the run's outputs (auv_mj.outputs: scenario.toml, trajectory.csv,
                             metrics.json; recording.rrd and figures/ only if asked for);
                             error.txt instead of metrics.json if the run raised
    summary.json, summary.md the statistics (below)

Workers take plain data (the resolved scenario dict and an output folder) and build the MuJoCo
model themselves; nothing MuJoCo is ever pickled. A run is written into a hidden folder beside its
destination and renamed into place when complete, so `<scenario>/seed_<k>/metrics.json` exists
only for a finished run: rerunning a campaign skips those seeds (after checking that the stored
scenario is the one asked for) and runs the rest. A run that raises (in the worker or in the
pool) is recorded as failed with its traceback and does not stop the others (a worker process
that dies outright breaks the pool: the runs it took down are run again one at a time, so only
the culprit is lost); a diverged run keeps its partial outputs and is reported.

Statistics (`summarize`), over the runs that finished without diverging, for every numeric
metric (booleans as 0/1, so the mean of `settled` is the fraction settled; a metric that is null
in a run, e.g. the settling time of a run that never settled, is left out of that metric's n):
    per scenario   n, mean, sample std (ddof 1), and the 95 % two-sided Student-t interval of
                   the mean, mean +- t(0.975, n-1) s / sqrt(n)
    per pair A, B  (in the order given, A - B) the same on the per-seed differences A_k - B_k over
                   the seeds where both have a value (a paired t interval), the two-sided
                   p-value of the paired t test, and the mean difference relative to B's mean.
An interval that excludes 0 means the difference is significant at 5 %.

Executors: "local" (default) uses a ProcessPoolExecutor with the spawn start method (no fork of
a process that may hold rerun or MuJoCo threads). "dask" uses dask.distributed (the optional
`dask` extra): with `address` it connects to a running scheduler, otherwise it starts a
LocalCluster of `workers` single-threaded processes. With Dask the worker writes the run into
its own temporary folder and sends the files back, so a cluster needs no shared file system,
only auv_mj installed on every worker (same version: the runs are bit-identical only then).
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import tempfile
import time
import tomllib
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from .build import build_id
from .errors import BadInput

EXECUTORS = ("local", "dask")
CONFIDENCE = 0.95
INTERVAL_METHOD = ("95 % two-sided Student-t interval of the mean: mean +- t(0.975, n-1) * s / sqrt(n), "
                   "s the sample std (ddof 1); paired: the same on per-seed differences A - B")
# not compared when deciding whether a stored run is the one asked for (they change no number)
_COSMETIC = {("output", "recording"), ("output", "figures"), ("description",)}


@dataclass(frozen=True)
class Job:
    """One run: plain, picklable data. `scenario` is the resolved scenario dict (seed set)."""

    scenario: dict
    out: str                               # the run's folder, DIR/<scenario>/seed_<k>
    ship: bool = False                     # return the files instead of writing them (Dask)

    @property
    def name(self) -> str:
        return self.scenario["name"]

    @property
    def seed(self) -> int:
        return self.scenario["seed"]


@dataclass
class Outcome:
    name: str
    seed: int
    status: str                            # "ok", "diverged" or "failed"
    reason: str | None = None              # why it diverged, or the exception
    traceback: str | None = None
    wall_s: float = 0.0
    cpu_s: float = 0.0                     # CPU time of the worker process for this run
    files: dict | None = field(default=None, repr=False)   # relative path -> bytes (ship mode)


@dataclass
class CampaignResult:
    summary: dict
    executed: list[Outcome]
    skipped: int
    wall_s: float

    @property
    def n_failed(self) -> int:
        return sum(1 for o in self.executed if o.status == "failed")

    @property
    def n_diverged(self) -> int:
        return sum(1 for o in self.executed if o.status == "diverged")


# --- the worker ---------------------------------------------------------------------------------

def run_job(job: Job) -> Outcome:
    """Simulate one run and write its outputs (or return them, in ship mode). Never raises: an
    exception becomes a failed Outcome with its traceback."""
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        from . import outputs, runner
        result = runner.run(job.scenario)
        if result.interrupted:           # the runner keeps what it made; a campaign reruns it
            raise KeyboardInterrupt
        if result.failed:
            return Outcome(job.name, job.seed, "failed", result.failed, result.traceback,
                           time.perf_counter() - t0, time.process_time() - c0)
        if job.ship:
            with tempfile.TemporaryDirectory(prefix="auv_mj-run-") as tmp:
                outputs.write(tmp, result)
                files = {str(p.relative_to(tmp)): p.read_bytes() for p in Path(tmp).rglob("*") if p.is_file()}
        else:
            files = None
            _install(Path(job.out), lambda d: outputs.write(d, result))
        status = "diverged" if result.diverged else "ok"
        return Outcome(job.name, job.seed, status, result.diverged, None, time.perf_counter() - t0,
                       time.process_time() - c0, files)
    except Exception as exc:     # noqa: BLE001 - reported, never lost
        return Outcome(job.name, job.seed, "failed", f"{type(exc).__name__}: {exc}", traceback.format_exc(),
                       time.perf_counter() - t0, time.process_time() - c0)


def _install(final: Path, fill: Callable[[Path], object]) -> None:
    """Fill a hidden sibling folder, then rename it to `final`: a run folder is complete or absent."""
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.parent / f".{final.name}.partial-{uuid.uuid4().hex[:8]}"
    try:
        tmp.mkdir()
        fill(tmp)
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _write_files(root: Path, files: dict) -> None:
    for rel, data in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)


def _record(outcome: Outcome, job: Job) -> None:
    """Parent side: put a shipped run in place, or leave error.txt for a failed one."""
    if outcome.status == "failed":
        _install(Path(job.out), lambda d: (d / "error.txt").write_text(
            f"{outcome.reason}\n\n{outcome.traceback or ''}"))
    elif outcome.files is not None:
        files, outcome.files = outcome.files, None
        _install(Path(job.out), lambda d: _write_files(d, files))


# --- planning and resuming ---------------------------------------------------------------------

def seed_list(n: int, start: int = 1) -> list[int]:
    if n < 1:
        raise BadInput(f"--seeds must be at least 1, got {n}")
    if start < 0:
        raise BadInput(f"--seed-start must be >= 0, got {start}")
    return list(range(start, start + n))


def plan(scenarios: Iterable[str], seeds: Iterable[int], out: str | Path, overrides: Iterable[str] = (),
         recording: bool = False, figures: bool = False) -> list[Job]:
    """Resolve every scenario (a bad file or --set fails here, before anything runs) and make one
    job per (scenario, seed), scenario-major."""
    from . import scenario as scn
    out = Path(out)
    resolved = []
    for s in scenarios:
        sc = scn.load(s, list(overrides))
        sc["output"]["recording"] = bool(recording)
        sc["output"]["figures"] = bool(figures)
        resolved.append(sc)
    names = [sc["name"] for sc in resolved]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BadInput(f"two scenarios share the name {dup[0]!r}: give one of them another `name` key")
    jobs = []
    for sc in resolved:
        for k in seeds:
            s = copy.deepcopy(sc)
            s["seed"] = int(k)
            jobs.append(Job(s, str(out / sc["name"] / f"seed_{k}")))
    return jobs


def read_metrics(run_dir: Path) -> dict | None:
    """The run's metrics if its metrics.json is complete (valid JSON with every key the runner
    writes, the last being auv_mj_version), else None."""
    try:
        m = json.loads((Path(run_dir) / "metrics.json").read_text())
    except (OSError, ValueError):
        return None
    if not (isinstance(m, dict) and "diverged" in m and "auv_mj_version" in m):
        return None
    return None if m.get("interrupted") or m.get("failed") else m      # (run folders of `auv-mj run`)


def _flat(d: dict, prefix=()) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict) and v:
            out.update(_flat(v, prefix + (k,)))
        else:
            out[prefix + (k,)] = v
    return out


def scenario_mismatch(run_dir: Path, sc: dict) -> str | None:
    """The first key whose value differs between the run's stored scenario.toml and `sc`."""
    from .recording import _tomlable
    try:
        stored = tomllib.loads((Path(run_dir) / "scenario.toml").read_text())
    except (OSError, tomllib.TOMLDecodeError):
        return "scenario.toml (missing or unreadable)"
    a, b = _flat(stored), _flat(_tomlable(sc))
    for key in sorted(set(a) | set(b)):
        if key not in _COSMETIC and a.get(key) != b.get(key):
            return ".".join(key)
    return None


def pending(jobs: list[Job], redo: bool = False) -> tuple[list[Job], int]:
    """The jobs still to run, and how many are skipped as already complete."""
    todo, skipped = [], 0
    for job in jobs:
        d = Path(job.out)
        m = None if redo else read_metrics(d)
        if m is not None:
            key = scenario_mismatch(d, job.scenario)
            if key is not None:
                raise BadInput(f"{d} holds a run of a different scenario ({key} differs): use another "
                               "--out, or --redo to run it again")
            if m.get("auv_mj_build") != build_id():
                raise BadInput(f"{d} holds a run made by another build of auv_mj (code or model "
                               f"changed: {m.get('auv_mj_build', 'unknown')} vs {build_id()}): use "
                               "another --out, or --redo to run it again")
            skipped += 1
        else:
            todo.append(job)
    return todo, skipped


# --- executing ---------------------------------------------------------------------------------

_ONE_THREAD = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _single_threaded() -> None:
    """Local worker initializer, before numpy is imported there: one BLAS thread per worker
    process (the runs parallelise by process; idle BLAS threads would only contend for the
    cores). Dask's nanny sets the same variables for its workers. Workers ignore SIGINT: a
    Ctrl-C reaches the whole process group, and only the parent decides (it stops them)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for var in _ONE_THREAD:
        os.environ.setdefault(var, "1")


def _stop_pool(pool) -> None:
    """Stop a process pool now: cancel what is queued and terminate the running workers (the
    executor would otherwise wait for their runs to end, at exit if not before). A second
    Ctrl-C while this runs is ignored, so the workers never outlive the parent."""
    import signal
    procs = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:                   # not the main thread: nothing to shield
        old = None
    try:
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)
            if p.is_alive():
                p.kill()
                p.join(timeout=5)
        # the executor's manager thread closes its wakeup pipe when it sees the workers gone;
        # left running, it races the interpreter's exit hook that writes to that pipe
        # (CPython 3.11: "OSError: Bad file descriptor" printed at exit)
        if manager is not None:
            manager.join(timeout=10)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


def execute(jobs: list[Job], workers: int = 1, executor: str = "local", address: str | None = None,
            progress: Callable[[int, int, Outcome], None] | None = None,
            worker: Callable[[Job], Outcome] = run_job) -> list[Outcome]:
    """Run `jobs` and record each as it finishes; returns the outcomes in completion order.
    `worker` must be a module-level function (it is pickled by reference)."""
    if not jobs:
        return []
    if workers < 1:
        raise BadInput(f"--workers must be at least 1, got {workers}")
    if executor == "local":
        return _execute_local(jobs, workers, progress, worker)
    if executor == "dask":
        return _execute_dask(jobs, workers, address, progress, worker)
    raise BadInput(f"--executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")


def _finish(job: Job, outcome: Outcome, outcomes: list, progress, total: int) -> None:
    _record(outcome, job)
    outcomes.append(outcome)
    if progress is not None:
        progress(len(outcomes), total, outcome)


def _crash(job: Job, exc: BaseException) -> Outcome:
    tb = "".join(traceback.format_exception(exc))
    return Outcome(job.name, job.seed, "failed", f"{type(exc).__name__}: {exc}", tb)


def _execute_local(jobs, workers, progress, worker) -> list[Outcome]:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    ctx = mp.get_context("spawn")
    outcomes: list[Outcome] = []
    broken = []
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=ctx, initializer=_single_threaded)
    try:
        futures = {pool.submit(worker, job): job for job in jobs}
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                outcome = fut.result()
            except BrokenProcessPool:
                broken.append(job)
                continue
            except Exception as exc:     # noqa: BLE001 - e.g. the worker function itself raised
                outcome = _crash(job, exc)
            _finish(job, outcome, outcomes, progress, len(jobs))
    except BaseException:                # Ctrl-C, SIGTERM: stop the workers, do not wait for them
        _stop_pool(pool)
        raise
    pool.shutdown()
    # a worker process that died (segfault, out of memory) broke the pool and failed every run
    # still in it: run those again one at a time, so that the culprit takes only itself down
    pool = None
    try:
        for job in sorted(broken, key=lambda j: (j.name, j.seed)):
            pool = pool or ProcessPoolExecutor(max_workers=1, mp_context=ctx, initializer=_single_threaded)
            try:
                outcome = pool.submit(worker, job).result()
            except BrokenProcessPool as exc:
                outcome = _crash(job, exc)
                _stop_pool(pool)         # (joins its manager thread: no race with the exit)
                pool = None
            except Exception as exc:     # noqa: BLE001
                outcome = _crash(job, exc)
            _finish(job, outcome, outcomes, progress, len(jobs))
    finally:
        if pool is not None:
            _stop_pool(pool)
    return outcomes


def _execute_dask(jobs, workers, address, progress, worker) -> list[Outcome]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise BadInput("--executor dask needs dask.distributed: pip install 'auv_mj[dask]'") from None
    import dataclasses
    jobs = [dataclasses.replace(j, ship=True) for j in jobs]
    cluster = None
    outcomes: list[Outcome] = []
    try:
        if address:
            client = Client(address)
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        with client:
            futures = {client.submit(worker, job, pure=False, key=f"auv_mj-{job.name}-seed{job.seed}-{uuid.uuid4().hex[:6]}"): job
                       for job in jobs}
            for fut in as_completed(list(futures)):
                job = futures[fut]
                try:
                    outcome = fut.result()
                except Exception as exc:     # noqa: BLE001 - a worker lost, a task erred
                    outcome = _crash(job, exc)
                fut.release()
                _finish(job, outcome, outcomes, progress, len(jobs))
    except OSError as exc:
        raise BadInput(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    finally:
        if cluster is not None:
            cluster.close()
    return outcomes


# --- statistics --------------------------------------------------------------------------------

def _t975(dof: int) -> float:
    from scipy.stats import t
    return float(t.ppf(0.5 + CONFIDENCE / 2, dof))


def describe(values: list[float]) -> dict:
    """n, mean, sample std and the 95 % t interval of the mean (None where n is too small)."""
    n = len(values)
    if n == 0:
        return {"n": 0, "mean": None, "std": None, "ci95": None}
    mean = math.fsum(values) / n
    if n == 1:
        return {"n": 1, "mean": mean, "std": None, "ci95": None}
    std = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
    half = _t975(n - 1) * std / math.sqrt(n)
    return {"n": n, "mean": mean, "std": std, "ci95": [mean - half, mean + half]}


def paired(a: dict[int, float], b: dict[int, float]) -> dict:
    """Statistics of the per-seed differences a_k - b_k over the seeds both have, with the
    paired t test's two-sided p-value and the mean difference relative to b's mean there."""
    seeds = sorted(set(a) & set(b))
    d = describe([a[k] - b[k] for k in seeds])
    d["seeds"] = seeds
    d["p"] = None
    if d["n"] >= 2:
        if d["std"] > 0:
            from scipy.stats import t
            tstat = d["mean"] / (d["std"] / math.sqrt(d["n"]))
            d["p"] = float(2 * t.sf(abs(tstat), d["n"] - 1))
        else:
            d["p"] = 1.0 if d["mean"] == 0 else 0.0
    mb = math.fsum(b[k] for k in seeds) / len(seeds) if seeds else 0.0
    d["relative"] = d["mean"] / mb if seeds and mb != 0 else None
    return d


def _numeric(v) -> float | None:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)) and math.isfinite(v):
        return float(v)
    return None


def collect(out: str | Path, names: list[str], seeds: list[int]) -> dict:
    """What is on disk for each planned run: status, reason and metrics."""
    out = Path(out)
    runs = {}
    for name in names:
        runs[name] = {}
        for k in seeds:
            d = out / name / f"seed_{k}"
            m = read_metrics(d)
            if m is not None:
                runs[name][k] = {"status": "diverged" if m.get("diverged") else "ok",
                                 "reason": m.get("diverged"), "metrics": m}
            elif (d / "error.txt").is_file():
                runs[name][k] = {"status": "failed", "metrics": None,
                                 "reason": (d / "error.txt").read_text().splitlines()[0]}
            else:
                runs[name][k] = {"status": "missing", "reason": "not run (interrupted?)", "metrics": None}
    return runs


def summarize(runs: dict[str, dict[int, dict]], meta: dict | None = None) -> dict:
    """summary.json's content from `collect()`-shaped data (also usable on synthetic metrics)."""
    names = list(runs)
    values: dict[str, dict[str, dict[int, float]]] = {}       # scenario -> metric -> seed -> value
    metric_names: dict[str, None] = {}                           # in first-seen order
    counts, failures = {}, []
    for name in names:
        counts[name] = {"ok": 0, "diverged": 0, "failed": 0, "missing": 0}
        values[name] = {}
        for k, r in runs[name].items():
            counts[name][r["status"]] += 1
            if r["status"] != "ok":
                failures.append({"scenario": name, "seed": k, "status": r["status"], "reason": r.get("reason")})
                continue
            for key, v in r["metrics"].items():
                x = _numeric(v)
                if x is not None:
                    metric_names.setdefault(key)
                    values[name].setdefault(key, {})[k] = x
    per_scenario = {name: {"runs": len(runs[name]), **{f"n_{s}": c for s, c in counts[name].items()},
                           "metrics": {m: describe(list(values[name].get(m, {}).values())) for m in metric_names}}
                    for name in names}
    pairs = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            pairs.append({"a": a, "b": b, "difference": "a - b, same seed",
                          "metrics": {m: paired(values[a].get(m, {}), values[b].get(m, {}))
                                      for m in metric_names}})
    return {**(meta or {}), "interval": INTERVAL_METHOD, "scenarios": names,
            "per_scenario": per_scenario, "paired": pairs, "failures": failures}


def _g(x) -> str:
    if x is None:
        return "n/a"
    return f"{x:.4g}"


def format_interval(c) -> str:
    return "n/a" if c is None else f"[{c[0]:.4g}, {c[1]:.4g}]"


def markdown(summary: dict) -> str:
    lines = ["# Campaign summary", ""]
    if summary.get("interrupted"):
        lines += ["**Interrupted**: the runs not finished are missing; the same command runs them.", ""]
    if "seeds" in summary:
        s = summary["seeds"]
        lines.append(f"Seeds {s[0]}..{s[-1]} ({len(s)}) on every scenario"
                     + (f"; overrides: {', '.join(f'`{o}`' for o in summary['overrides'])}"
                        if summary.get("overrides") else "") + ".")
    lines += [f"Intervals: {summary['interval']}. Statistics over the runs that finished without diverging.", ""]
    for name, ps in summary["per_scenario"].items():
        lines += [f"## {name}", "",
                  f"{ps['n_ok']} ok, {ps['n_diverged']} diverged, {ps['n_failed']} failed, "
                  f"{ps['n_missing']} missing of {ps['runs']} runs.", "",
                  "| metric | n | mean | std | 95 % CI of the mean |", "| --- | ---: | ---: | ---: | --- |"]
        for m, d in ps["metrics"].items():
            lines.append(f"| {m} | {d['n']} | {_g(d['mean'])} | {_g(d['std'])} | {format_interval(d['ci95'])} |")
        lines.append("")
    for pr in summary["paired"]:
        lines += [f"## {pr['a']} - {pr['b']} (paired by seed)", "",
                  "| metric | n | mean difference | 95 % CI | p (paired t) | relative to b |",
                  "| --- | ---: | ---: | --- | ---: | ---: |"]
        for m, d in pr["metrics"].items():
            sig = " *" if d["ci95"] is not None and (d["ci95"][0] > 0 or d["ci95"][1] < 0) else ""
            rel = "n/a" if d["relative"] is None else f"{100 * d['relative']:+.1f} %"
            lines.append(f"| {m} | {d['n']} | {_g(d['mean'])}{sig} | {format_interval(d['ci95'])} | {_g(d['p'])} | {rel} |")
        lines += ["", "`*`: the interval excludes 0.", ""]
    if summary["failures"]:
        lines += ["## Runs not in the statistics", "", "| scenario | seed | status | reason |",
                  "| --- | ---: | --- | --- |"]
        for f in summary["failures"]:
            lines.append(f"| {f['scenario']} | {f['seed']} | {f['status']} | {(f['reason'] or '').replace('|', '/')} |")
        lines.append("")
    return "\n".join(lines)


def write_summary(out: str | Path, summary: dict) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "summary.md").write_text(markdown(summary))


# --- the whole campaign ------------------------------------------------------------------------

def run(scenarios: list[str], seeds: list[int], out: str | Path, workers: int = 1,
        overrides: list[str] = (), executor: str = "local", address: str | None = None,
        recording: bool = False, figures: bool = False, redo: bool = False,
        progress: Callable[[int, int, Outcome], None] | None = None,
        worker: Callable[[Job], Outcome] = run_job) -> CampaignResult:
    """Plan, skip the finished seeds, run the rest, and write summary.json / summary.md over
    every planned run (the skipped ones included)."""
    t0 = time.perf_counter()
    jobs = plan(scenarios, seeds, out, overrides, recording, figures)
    todo, skipped = pending(jobs, redo)
    outcomes: list[Outcome] = []

    def record(done, total, outcome):
        outcomes.append(outcome)
        if progress is not None:
            progress(done, total, outcome)

    def summary_now(interrupted: bool) -> dict:
        names = list(dict.fromkeys(j.name for j in jobs))
        meta = {"seeds": list(seeds), "overrides": list(overrides), "executor": executor,
                "workers": workers, "executed": len(outcomes), "skipped": skipped,
                "wall_s": time.perf_counter() - t0, "interrupted": interrupted}
        summary = summarize(collect(out, names, list(seeds)), meta)
        write_summary(out, summary)
        return summary

    try:
        execute(todo, workers, executor, address, record, worker)
    except KeyboardInterrupt:            # SIGINT or SIGTERM: the summary of what finished, then out
        _remove_partials(jobs)
        summary_now(True)
        raise
    summary = summary_now(False)
    return CampaignResult(summary, outcomes, skipped, summary["wall_s"])


def _remove_partials(jobs: list[Job]) -> None:
    """The hidden folders of runs a stopped worker was writing (see _install)."""
    for parent in {Path(j.out).parent for j in jobs}:
        for p in parent.glob(".seed_*.partial-*"):
            shutil.rmtree(p, ignore_errors=True)
