"""`auv-mj maneuver NAME`: a standard manoeuvre (ITTC/IMO) on the open-loop vehicle -> --out DIR.

NAME: turning_circle, zigzag, pullout, spiral, depth_step, speed_trial, or all. Writes
results.json (the standard keys, null where not measured), details.json, report.md and
figures/*.png. When one command runs several manoeuvres (all, or the default zig-zag pair), each
goes into DIR/<label>/, DIR/report.md lists them and DIR/results.json is the first one's.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import BadInput
from ..params import DAMPING
from ..schema import ConfigError

CHOICES = ("turning_circle", "zigzag", "pullout", "spiral", "depth_step", "speed_trial", "all")


def add_parser(sub) -> None:
    p = sub.add_parser("maneuver", help="run a standard manoeuvre (turning circle, zig-zag, ...)",
                       description=__doc__)
    p.add_argument("name", choices=CHOICES, metavar="NAME", help=", ".join(CHOICES))
    p.add_argument("--speed", type=float, default=1.5, metavar="U",
                   help="approach speed, m/s (default 1.5, REMUS cruise)")
    p.add_argument("--angle", metavar="DEG",
                   help="rudder angle in deg, > 0 turns to starboard (turning circle, pull-out: "
                        "default the fin limit; spiral: the sweep limit); zig-zag: RUDDER/HEADING, "
                        "e.g. 10/10 or 20/20 (default: both 10/10 and 20/20, a rudder beyond the "
                        "fin limit run at the fin limit and said so)")
    p.add_argument("--out", type=Path, help="output folder (default out/maneuver_<NAME>)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="procedure setting (e.g. dt=0.001, depth=20, spiral_hold_s=40) or vehicle "
                        "parameter (params.N_uv=-10); repeatable; details.json lists them all")
    p.add_argument("--damping", choices=tuple(DAMPING), default="estimated",
                   help="the vehicle's damping terms: 'estimated' (default: Prestero's strip-theory "
                        "estimates, models/remus100.toml) or 'sea_trial' (his values adjusted to the "
                        "REMUS sea trials, models/remus100_sea_trial.toml; docs/maneuvers.md)")
    p.add_argument("--quiet", action="store_true", help="no summary")
    p.set_defaults(func=run)


def _angle(text: str | None, what: str) -> float | None:
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise BadInput(f"--angle {text!r}: expected a number of degrees for {what}") from None


def _zigzag_pairs(text: str | None, fin_max_deg: float) -> list[tuple[float, float, str]]:
    """(rudder, heading switch, note) pairs from --angle A/B or A; default 10/10 and 20/20."""
    if text is None:
        pairs = []
        for a in (10.0, 20.0):
            if a > fin_max_deg + 1e-9:
                pairs.append((fin_max_deg, a, f"the standard {a:g}/{a:g} zig-zag asks for {a:g} deg "
                              f"of rudder, beyond the fin limit {fin_max_deg:.2f} deg: run with "
                              f"the rudder at the fin limit ({fin_max_deg:.2f}/{a:g})"))
            else:
                pairs.append((a, a, ""))
        return pairs
    parts = text.split("/")
    try:
        if len(parts) == 1:
            a = float(parts[0])
            return [(a, abs(a), "")]
        if len(parts) == 2:
            return [(float(parts[0]), float(parts[1]), "")]
    except ValueError:
        pass
    raise BadInput(f"--angle {text!r}: expected RUDDER/HEADING in degrees for the zig-zag, e.g. 10/10")


def _make(name, vehicle, args, settings):
    import math

    from ..maneuvers import procedures as P
    fin_deg = math.degrees(vehicle.params["fin_max"])
    if name == "turning_circle":
        a = _angle(args.angle, name)
        return [(P.turning_circle, (vehicle, args.speed, fin_deg if a is None else a, settings), "")]
    if name == "pullout":
        a = _angle(args.angle, name)
        return [(P.pullout, (vehicle, args.speed, fin_deg if a is None else a, settings), "")]
    if name == "spiral":
        a = _angle(args.angle, name)
        return [(P.spiral, (vehicle, args.speed, fin_deg if a is None else a, settings), "")]
    if name == "zigzag":
        return [(P.zigzag, (vehicle, args.speed, a, b, settings), note)
                for a, b, note in _zigzag_pairs(args.angle, fin_deg)]
    if args.angle is not None:
        raise BadInput(f"--angle does not apply to {name}")
    if name == "depth_step":
        return [(P.depth_step, (vehicle, args.speed, settings), "")]
    return [(P.speed_trial, (vehicle, args.speed, settings), "")]


def run(args) -> int:
    from .. import Vehicle
    from ..maneuvers import procedures as P
    from ..maneuvers import report

    settings = P.Settings.from_overrides(args.overrides)
    settings.damping = args.damping
    try:
        vehicle = Vehicle(params=settings.params, damping=settings.damping)
    except ConfigError:
        raise                               # a broken models/ file: it names itself
    except ValueError as exc:
        raise BadInput(f"--set params.*: {exc}") from None
    out = args.out or Path("out") / f"maneuver_{args.name}"
    names = [n for n in CHOICES if n != "all"] if args.name == "all" else [args.name]
    if args.name == "all" and args.angle is not None:
        raise BadInput("--angle does not apply to all (each manoeuvre uses its default)")
    jobs = []
    for name in names:
        for f, fargs, note in _make(name, vehicle, args, settings):
            jobs.append((name, f, fargs, note))
    for _, f, fargs, _ in jobs:       # every input checked before anything runs
        P.check_inputs(vehicle, args.speed, fargs[2] if f in (P.turning_circle, P.pullout,
                                                              P.spiral, P.zigzag) else None)
    t_all = time.perf_counter()
    outcomes, walls = [], {}
    multi = len(jobs) > 1
    for name, f, fargs, note in jobs:
        t0 = time.perf_counter()
        o = f(*fargs)
        if note:
            o.extra["note"] = note
        wall = time.perf_counter() - t0
        walls[o.label] = wall
        where = out / o.label if multi else out
        report.write(where, o, settings, wall)
        outcomes.append(o)
        if not args.quiet:
            got = ", ".join(f"{k} = {v:.4g}" for k, v in o.results.items()
                            if v is not None and (k not in ("speed_m_s", "thrust_N", "rudder_deg")
                                                 or o.name == "speed_trial"))
            print(f"{o.label}: {got or 'no result'} ({wall:.1f} s) -> {where}/", file=sys.stdout)
            if note:
                print(f"  note: {note}", file=sys.stdout)
            for n in report.notes(o):
                print(f"  note: {n}", file=sys.stdout)
    total = time.perf_counter() - t_all
    if multi:
        # the first manoeuvre's results also at the top, so DIR/results.json always exists
        import shutil
        shutil.copy(out / outcomes[0].label / "results.json", out / "results.json")
        (out / "report.md").write_text(report.suite_md(outcomes, walls, total))
    return 0
