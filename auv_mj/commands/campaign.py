"""`auv-mj campaign SCENARIO... --seeds N --workers W --out DIR`: every scenario on the same seeds
(seed-start .. seed-start + N - 1, default 1..N), in parallel, with per-scenario statistics and
paired (same-seed) differences in DIR/summary.json and DIR/summary.md.

Each run's outputs go to DIR/<scenario>/seed_<k>/ (no recording or figures unless asked for).
Rerunning the same command skips the finished seeds. Exit 0 when every run finished, 1 if a run
failed (raised), 3 if one diverged and none failed, 130 on SIGINT or SIGTERM (the workers are
stopped, the runs not finished are rerun next time); the summary is written in every case.

Distributed (optional extra `pip install 'auv_mj[dask]'`): `--executor dask` alone starts a local
Dask cluster of W worker processes; `--executor dask --address tcp://HOST:8786` uses a running
scheduler (`dask scheduler` on one machine, `dask worker tcp://HOST:8786 --nthreads 1
--nworkers auto` on each machine, auv_mj installed on all); W is then the cluster's business.
Workers send their files back, so no shared file system is needed.
"""

from __future__ import annotations

import sys

from ..campaign import EXECUTORS


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="run scenarios on many seeds in parallel, with statistics",
                       description=__doc__)
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO",
                   help="scenario files, or names of shipped ones (auv-mj list)")
    p.add_argument("--seeds", type=int, default=8, help="number of seeds per scenario (default 8)")
    p.add_argument("--seed-start", type=int, default=1, help="first seed (default 1): seeds are "
                   "seed-start .. seed-start + seeds - 1, the same for every scenario")
    p.add_argument("--workers", type=int, default=2, help="parallel worker processes (default 2)")
    p.add_argument("--out", default="out/campaign", help="output folder (default out/campaign)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key in every scenario, as for auv-mj run; repeatable")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local worker processes (default), or a Dask cluster (optional extra)")
    p.add_argument("--address", help="with --executor dask: the scheduler, e.g. tcp://10.0.0.5:8786 "
                   "(default: start a local cluster of --workers processes)")
    p.add_argument("--recording", action="store_true", help="also write each run's recording.rrd")
    p.add_argument("--figures", action="store_true", help="also write each run's figures/")
    p.add_argument("--redo", action="store_true", help="run every seed again, finished or not")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=run)


# (a set-point's error from settling or half-time, metrics.station_error; a path's cross-track
# error where there is one: a mean of None is not shown)
HEADLINE = ("rms_station_error_m", "rms_cross_track_error_m", "thrust_energy", "duty_cycle")


def run(args) -> int:
    from .. import campaign
    from ..errors import BadInput
    from ._progress import Progress

    if args.address and args.executor != "dask":
        raise BadInput("--address needs --executor dask")
    from ..outdir import check_path
    args.out = check_path(args.out)
    seeds = campaign.seed_list(args.seeds, args.seed_start)
    bar = Progress("campaign (starting the workers)", args.quiet)
    bar(0.0)

    def progress(done, total, outcome):
        if outcome.status != "ok" and not args.quiet:
            bar.done()
            print(f"{outcome.name} seed {outcome.seed}: {outcome.status}: {outcome.reason}", file=sys.stderr)
        bar.label = f"campaign {done}/{total}"
        bar(done / total)

    res = campaign.run(args.scenarios, seeds, args.out, workers=args.workers, overrides=args.overrides,
                       executor=args.executor, address=args.address, recording=args.recording,
                       figures=args.figures, redo=args.redo, progress=progress)
    bar.done()
    s = res.summary
    if not args.quiet:
        print(f"{len(s['scenarios'])} scenarios x {len(seeds)} seeds: {len(res.executed)} run, "
              f"{res.skipped} already done, {res.wall_s:.1f} s -> {args.out}/summary.md")
        for name, ps in s["per_scenario"].items():
            cells = []
            for m in HEADLINE:
                d = ps["metrics"].get(m)
                if d and d["mean"] is not None:
                    cells.append(f"{m} {d['mean']:.4g}" + (f" {campaign.format_interval(d['ci95'])}" if d["ci95"] else ""))
            print(f"  {name}: {ps['n_ok']} ok, {ps['n_diverged']} diverged, {ps['n_failed']} failed; "
                  + "; ".join(cells))
        for pr in s["paired"]:
            cells = []
            for m in HEADLINE:
                d = pr["metrics"].get(m)
                if d and d["mean"] is not None:
                    cells.append(f"{m} {d['mean']:+.4g} {campaign.format_interval(d['ci95'])}")
            print(f"  {pr['a']} - {pr['b']}: " + "; ".join(cells))
    statuses = {f["status"] for f in s["failures"]}
    if "failed" in statuses or "missing" in statuses:
        return 1
    return 3 if "diverged" in statuses else 0
