"""`auv-mj replay REC.rrd`: re-simulate a recording's embedded scenario and compare every
logged variable. Exit 0 within --tol, 1 on a divergence (the first one is named), 2 when the
file is not a usable auv_mj recording. `auv-mj replay --update-golden` regenerates
tests/golden/ from its manifest."""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from ..errors import BadInput
from ..paths import ROOT

GOLDEN = ROOT / "tests" / "golden"


def add_parser(sub) -> None:
    from ..replay import DEFAULT_TOL
    p = sub.add_parser("replay", help="replay a recording and compare", description=__doc__)
    p.add_argument("recording", nargs="?", type=Path, help="an .rrd written by auv-mj")
    p.add_argument("--tol", type=float, default=DEFAULT_TOL,
                   help=f"largest absolute deviation accepted, in each variable's unit (default {DEFAULT_TOL:g}: "
                        "the same machine and versions replay bit for bit)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="what-if: change a scenario key (e.g. vehicle.params.X_uu=-1.782); repeatable")
    p.add_argument("--out", type=Path, help="write the replayed run like auv-mj run, its .rrd holding both runs")
    p.add_argument("--rows", type=int, default=10, help="rows of the deviation table (default 10)")
    p.add_argument("--video", type=Path, help="render the replay to this MP4 (headless MuJoCo renderer)")
    p.add_argument("--log-frames", action="store_true", help="with --out and --video: log the frames into the new .rrd")
    p.add_argument("--update-golden", action="store_true", help="regenerate tests/golden/*.rrd from its manifest")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=run)


def update_golden(quiet: bool = False) -> int:
    from .. import recording, runner, scenario
    manifest = tomllib.loads((GOLDEN / "manifest.toml").read_text())
    for name, entry in manifest.items():
        sc = scenario.load(entry["scenario"], entry.get("set", []))
        result = runner.run(sc)
        path = GOLDEN / f"{name}.rrd"
        recording.write(path, result)
        if not quiet:
            print(f"wrote {path} ({len(result.log)} rows, {path.stat().st_size / 1024:.0f} KiB)")
    return 0


def run(args) -> int:
    from .. import replay
    from ._progress import Progress

    if args.update_golden:
        return update_golden(args.quiet)
    if args.recording is None:
        raise BadInput("give a recording to replay (or --update-golden)")
    if args.log_frames and not (args.out and args.video):
        raise BadInput("--log-frames needs --out and --video")
    bar = Progress(f"replay {args.recording.name}", args.quiet)
    report = replay.replay(args.recording, args.overrides, args.tol, progress=bar)
    bar.done()
    for note in report.notes:
        print(f"note: {note}")
    print(replay.format_table(report, args.rows))
    frames = []
    if args.video:
        from .. import video
        try:
            frames = video.write_mp4(args.video, report.result, keep_frames=args.log_frames)
            print(f"wrote {args.video} ({len(frames) or 'all'} frames)")
        except video.NoGL as exc:
            print(f"video skipped: {exc}", file=sys.stderr)
    if args.out:
        from .. import outputs
        outputs.write(args.out, report.result, recorded=report.recorded, frames=frames)
        print(f"replayed run written to {args.out}/ (recording.rrd holds the recorded and the replayed run)")
    first = report.first_divergence
    if first is None:
        print(f"replay matches: largest deviation {report.max_abs_dev:.3g} <= tol {args.tol:g}")
        return 0
    print(f"DIVERGED: {first.variable} departs first, at t = {first.first_t:.3f} s (largest deviation "
          f"{first.abs_dev:.3g} at t = {first.t:.3f} s: recorded {first.recorded:.8g}, replayed "
          f"{first.replayed:.8g}); tol {args.tol:g}")
    return 1
