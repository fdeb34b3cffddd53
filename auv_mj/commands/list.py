"""`auv-mj list`: the shipped scenarios with their one-line descriptions."""

from __future__ import annotations


def add_parser(sub) -> None:
    p = sub.add_parser("list", help="list the shipped scenarios", description=__doc__)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..paths import SCENARIOS_DIR
    from ..schema import load_toml
    from ..scenario import shipped

    for path in shipped():
        desc = load_toml(path).get("description", "")
        print(f"{path.stem:28s} {desc}")
    print(f"{'paper_example':28s} the paper's Section 4 example (auv-mj paper)")
    print(f"\n(files in {SCENARIOS_DIR})")
    return 0
