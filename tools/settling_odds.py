"""How often a station-keeping run settles within 120 s, against its error: the issue's "every run
settled within 120 s" read as a bound on the rms (docs/control.md history 40).

    python tools/settling_odds.py OUT [OUT ...]

OUT: a directory of campaigns as `tools/control_campaigns.py --out OUT` writes it (one campaign
per row, OUT/ROW/summary.json). Reads each campaign's own seeds (its summary's; every seed_*
folder if it has none), keeps the completed set-point runs (no path, no divergence) and
prints, per band of the second-half rms, the runs in it and the fraction settled (inside
0.5 m from then on) by 120 s (`control_campaigns.settled_within`). The second half, not the table's error, since that one
depends on the settling time itself.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from control_campaigns import settled_within  # (a sibling tool: the tables' "settled within 120 s")

BANDS = (0.0, 0.15, 0.18, 0.20, 0.22, 0.25, 0.30, 0.40, float("inf"))


def runs(dirs) -> list[tuple[float, bool]]:
    out = []
    files = []
    for d in dirs:
        for row in sorted(p for p in Path(d).iterdir() if p.is_dir()):
            summary = row / "summary.json"
            seeds = json.loads(summary.read_text()).get("seeds") if summary.is_file() else None
            for sc in sorted(p for p in row.iterdir() if p.is_dir()):
                if seeds is None:
                    files += sorted(sc.glob("seed_*/metrics.json"))
                else:
                    files += [f for f in (sc / f"seed_{k}" / "metrics.json" for k in seeds) if f.is_file()]
    for f in files:
        m = json.loads(f.read_text())
        if m.get("diverged") or m.get("rms_cross_track_error_m") is not None:
            continue
        if m.get("rms_position_error_second_half_m") is None:
            continue
        out.append((m["rms_position_error_second_half_m"], settled_within(m)))
    return out


def table(rs) -> list[str]:
    lines = ["| second-half rms [m] | runs | settled within 120 s |", "|---|---|---|"]
    for lo, hi in zip(BANDS[:-1], BANDS[1:]):
        sel = [ok for e, ok in rs if lo <= e < hi]
        if sel:
            top = f"{hi:.2f}" if hi != float("inf") else ""
            lines.append(f"| {lo:.2f}-{top} | {len(sel)} | {sum(sel) / len(sel):.2f} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", type=Path)
    a = ap.parse_args(argv)
    missing = [d for d in a.dirs if not d.is_dir()]
    if missing:
        print(f"settling_odds: no such directory: {missing[0]}", file=sys.stderr)
        return 2
    rs = runs(a.dirs)
    if not rs:
        print("settling_odds: no completed set-point runs found", file=sys.stderr)
        return 2
    print("\n".join(table(rs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
