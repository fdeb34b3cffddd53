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
    p.add_argument("--out", type=Path, help="output folder (default: out/<scenario name>)")
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, dotted (e.g. current.mean=[0.1,0,0]); repeatable")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import outputs, runner, scenario
    from ._progress import Progress

    sc = scenario.load(args.scenario, args.overrides, args.seed)
    out = args.out or Path("out") / sc["name"]
    bar = Progress(f"{sc['name']}", args.quiet)
    result = runner.run(sc, progress=bar)
    bar.done()
    outputs.write(out, result)
    if result.diverged:
        raise Diverged(f"{result.diverged}; outputs up to then are in {out}/")
    if not args.quiet:
        m = result.metrics
        print(f"{sc['name']} ({sc['controller']['kind']}, seed {sc['seed']}): "
              f"rms error {_fmt(m['rms_position_error_m'])} m after settling at {_fmt(m['settling_time_s'])} s, "
              f"duty {m['duty_cycle']:.2f}, thrust energy {m['thrust_energy']:.1f} N^2 s, "
              f"{m['realtime_factor']:.1f}x real time -> {out}/", file=sys.stdout)
    return 0


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.3g}"
