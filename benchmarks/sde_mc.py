"""Paper SDE Monte Carlo throughput (paths x steps per second), by benchmarks/paper_mc.py: it
runs exactly what `auv-mj paper --runs 200` runs and times each controller's simulation. The
paths are vectorised, so the time is set by the 200,000 steps, hardly by the number of paths:
--quick runs the same 200 paths."""

from __future__ import annotations

import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

from . import paper_mc

RUNS = 200


def run(quick: bool = False) -> dict:
    with tempfile.TemporaryDirectory(prefix="auv_mj-bench-") as tmp:
        path = Path(tmp) / "paper_mc.json"
        argv, text = sys.argv, io.StringIO()
        sys.argv = ["paper_mc", "--runs", str(RUNS), "--json", str(path)]
        try:
            with contextlib.redirect_stdout(text):
                paper_mc.main()
        finally:
            sys.argv = argv
        print("\n".join(line for line in text.getvalue().splitlines() if not line.startswith("wrote ")))
        res = json.loads(path.read_text())
    res.pop("machine", None)          # the common machine record replaces it
    return res
