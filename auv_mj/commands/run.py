"""`auv-mj run [SCENARIO] --out DIR`: run one vehicle scenario headless and write its outputs."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import Diverged

DEFAULT = "station_keeping"


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run a vehicle scenario (default: station_keeping)",
                       description=__doc__)
    p.add_argument("scenario", nargs="?", default=DEFAULT,
                   help="scenario file, or the name of a shipped one (auv-mj list)")
    p.add_argument("--out", help="output folder (default: out/<scenario name>); refused if it holds "
                   "another run, unless --overwrite")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run already in --out (the whole folder, once this run ends)")
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, dotted (e.g. current.mean=[0.1,0,0]); repeatable")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import outputs, runner, scenario
    from ..outdir import OutputFolder
    from ..streaming import TrajectoryWriter
    from ._progress import Progress

    sc = scenario.load(args.scenario, args.overrides, args.seed)
    out = Path("out") / sc["name"] if args.out is None else args.out
    bar = Progress(f"{sc['name']}", args.quiet)
    with OutputFolder(out, overwrite=args.overwrite) as folder:
        out = folder.out
        with TrajectoryWriter(folder.tmp / "trajectory.csv") as traj:
            result = runner.run(sc, progress=bar, sink=traj)
        bar.done()
        try:
            outputs.write(folder.tmp, result, trajectory_written=True)
        finally:                             # even if a second Ctrl-C cuts the writing short
            folder.commit()
    if result.interrupted:
        print(f"auv-mj run: interrupted at t = {result.metrics['sim_time_s']:.3f} s; "
              f"outputs up to then are in {out}/", file=sys.stderr)
        return 130
    if result.failed:
        print(f"auv-mj run: failed: {result.failed}; outputs up to then are in {out}/ "
              f"(traceback in {out}/traceback.txt)", file=sys.stderr)
        return 1
    if result.diverged:
        raise Diverged(f"{result.diverged}; outputs up to then are in {out}/")
    if not args.quiet:
        m = result.metrics
        print(f"{sc['name']} ({sc['controller']['kind']}, seed {sc['seed']}): {_error(m, sc)}, "
              f"duty {m['duty_cycle']:.2f}, thrust energy {m['thrust_energy']:.1f} N^2 s, "
              f"{m['realtime_factor']:.1f}x real time -> {out}/", file=sys.stdout)
    return 0


def _error(m: dict, sc: dict) -> str:
    """The run's error in words: a path's cross-track error, or the rms after settling (and over
    the second half, the tables' error, for a run settled after half-time), or, for a run that
    never settled, over the run and its second half."""
    if len(sc["reference"]["points"]) > 1 and sc["reference"]["speed"] > 0:
        if m.get("rms_cross_track_error_m") is None:
            return "cross-track error not kept (see metrics.json)"
        return (f"cross-track error {_fmt(m['rms_cross_track_error_m'])} m rms while the reference "
                f"moves (max {_fmt(m['max_cross_track_error_m'])} m)")
    if m["settled"]:
        from ..metrics import settled_by_half_time
        late = ("" if settled_by_half_time(m) else
                f" (settled after half-time; {_fmt(m['rms_position_error_second_half_m'])} m "
                "over its second half)")
        return (f"rms error {_fmt(m['rms_position_error_m'])} m after settling at "
                f"{_fmt(m['settling_time_s'])} s" + late)
    return (f"not settled (within {sc['output']['settle_band']:g} m): rms error "
            f"{_fmt(m['rms_position_error_m'])} m over the run, "
            f"{_fmt(m['rms_position_error_second_half_m'])} m over its second half")


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.3g}"
