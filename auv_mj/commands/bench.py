"""`auv-mj bench [NAME ...] [--quick] [--out DIR]`: auv_mj's benchmarks, as `python -m benchmarks`
(the repository's benchmarks/ package, so a source checkout is needed): step cost against a bare
mj_step, rerun logging overhead, campaign throughput, the paper's SDE Monte Carlo. Tables on
stdout, JSON in benchmarks/results/ (or DIR); docs/benchmarks.md records the results."""

from __future__ import annotations

import sys

from ..errors import BadInput
from ..paths import ROOT


def _benchmarks():
    """The benchmarks package of the checkout this package is installed from, or None."""
    if not (ROOT / "benchmarks" / "__main__.py").is_file():
        return None
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    import benchmarks.__main__ as bm
    return bm


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help="run the benchmarks (step cost, logging, campaigns, paper Monte Carlo)",
                       description=__doc__)
    bm = _benchmarks()
    if bm is not None:
        bm.add_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    bm = _benchmarks()
    if bm is None:
        raise BadInput(f"no benchmarks/ beside the package ({ROOT}): auv-mj bench needs a source checkout")
    return bm.run(args, "auv-mj bench")
