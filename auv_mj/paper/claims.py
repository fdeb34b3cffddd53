"""claims.md: each claim of the paper's Section 4 (as listed in NOTES.md) against a run's numbers.

Built only from the files a run writes (gains.json, metrics.json, run.json), so the table can
be regenerated from any output directory: `claims_markdown(load_run(DIR))`. For a Monte-Carlo
run the median over paths is judged (robust to the rare path whose quadratic noise makes the
transient explode) and the mean with its 95 % interval is shown beside it.
"""

from __future__ import annotations

import json
from pathlib import Path


def load_run(directory: str | Path) -> dict:
    d = Path(directory)
    return {name: json.loads((d / f"{name}.json").read_text()) for name in ("gains", "metrics", "run")}


def _value(metrics: dict, ctrl: str, key: str):
    v = metrics[ctrl][key]
    return v["median"] if isinstance(v, dict) else v


def _show(metrics: dict, ctrl: str, key: str, unit: str = "") -> str:
    v = metrics[ctrl][key]
    if isinstance(v, dict):
        if v["median"] is None:
            return "n/a (no path)"
        lo, hi = v["ci95_mean"]
        return (f"median {_fmt(v['median'])}{unit} (mean {_fmt(v['mean'])}, 95 % CI "
                f"[{_fmt(lo)}, {_fmt(hi)}], n = {v['n']})")
    return "not reached" if v is None else f"{_fmt(v)}{unit}"


def _fmt(x) -> str:
    if x is None:
        return "n/a"
    ax = abs(x)
    if ax != 0 and (ax >= 1e4 or ax < 1e-2):
        return f"{x:.3g}"
    return f"{x:.3g}" if ax >= 100 else f"{x:.3f}".rstrip("0").rstrip(".")


def _within(x, lo, hi) -> bool | None:
    return None if x is None else lo <= x <= hi


def claims(run: dict) -> list[dict]:
    """One row per claim: claim, paper, measured, criterion, holds (True/False/None), note."""
    g, m = run["gains"], run["metrics"]
    v = lambda c, k: _value(m, c, k)          # noqa: E731 - a short accessor
    s = lambda c, k, u="": _show(m, c, k, u)  # noqa: E731
    pg, bs, pid = "probability_gain", "backstepping", "pid"
    rows = []

    def row(claim, paper, measured, criterion, holds, note=""):
        rows.append(dict(claim=claim, paper=paper, measured=measured, criterion=criterion,
                         holds=holds, note=note))

    t_pg = v(pg, "settling_time_s")
    row("With the probability gain the state settles in about 2 s", "about 2 s",
        s(pg, "settling_time_s", " s"), "settling time <= 2.5 s", _within(t_pg, 0, 2.5),
        "settled = |l1| stays within 2 % of |l1(0)|" +
        ("; faster than the paper says" if t_pg is not None and t_pg < 1.5 else ""))
    row("PID settles in about 10 s", "about 10 s", s(pid, "settling_time_s", " s"),
        "6.7 s <= settling time <= 15 s (factor 1.5)",
        _within(v(pid, "settling_time_s"), 10 / 1.5, 15.0),
        "the paper gives no PID gains: this judges the PID chosen in the scenario")
    row("Peak control effort about 200 (probability gain)", "about 200", s(pg, "peak_abs_u"),
        "100 <= peak |u| <= 400 (factor 2)", _within(v(pg, "peak_abs_u"), 100, 400),
        f"equals the saturation limit {run['run']['u_max']:g} by construction" if run["run"]["saturated"]
        else "observer peaking: the first samples of u are large (NOTES.md)")
    row("Peak control effort about 4 (PID)", "about 4", s(pid, "peak_abs_u"),
        "2 <= peak |u| <= 8 (factor 2)", _within(v(pid, "peak_abs_u"), 2, 8),
        f"the scenario limits the PID output to {run['run']['pid']['u_max']:g}")
    row("Actuator action time under 1 s (probability gain) vs 15 s (PID): time with u != 0",
        "< 1 s vs 15 s", f"{s(pg, 'actuator_on_time_s', ' s')} vs {s(pid, 'actuator_on_time_s', ' s')}",
        "probability-gain on time < 1 s", _within(v(pg, "actuator_on_time_s"), 0, 1.0),
        "with K0 = 0 the on time is the duty cycle (about the mean of P) times the duration")
    thr = run["run"].get("active_threshold")
    row("Same claim, action read as |u| above the active threshold", "< 1 s vs 15 s",
        f"{s(pg, 'active_time_s', ' s')} vs {s(pid, 'active_time_s', ' s')}",
        "probability-gain active time < 1 s", _within(v(pg, "active_time_s"), 0, 1.0),
        "active = |u| > " + (f"{thr:g}" if thr is not None else "the scenario's active_threshold"))
    e_pg, e_bs = v(pg, "control_energy"), v(bs, "control_energy")
    row("Intermittent actuation saves energy (integral of u^2) compared with backstepping",
        "energy saved", f"{s(pg, 'control_energy')} vs {s(bs, 'control_energy')}",
        "probability-gain energy < backstepping energy",
        None if None in (e_pg, e_bs) else e_pg < e_bs)
    i_pg, i_bs = v(pg, "iae"), v(bs, "iae")
    row("The probability gain suppresses the disturbance (IAE of l1) better than plain backstepping",
        "suppressed 'very well'", f"{s(pg, 'iae')} vs {s(bs, 'iae')}",
        "probability-gain IAE < backstepping IAE", None if None in (i_pg, i_bs) else i_pg < i_bs)
    row("H1* = 9.9609 (eqs. 35-37)", "9.9609",
        f"{g['H_star']:.3f} (correct P), {g['H_star_paper_P']:.3f} (the paper's printed P)",
        "|H1* - 9.9609| < 0.005", abs(g["H_star"] - 9.9609) < 0.005,
        f"the runs use H = {g['H']:g}, which is below the bound {g['H_star']:.3f} from the correct P")
    return rows


def claims_markdown(run: dict) -> str:
    r = run["run"]
    sat = f"saturated at |u| <= {r['u_max']:g}" if r["saturated"] else "unsaturated (as in the paper)"
    head = [
        "# The paper's Section 4 claims against this reproduction", "",
        f"Scenario `{r['scenario']}`, seed {r['seed']}, runs {r['runs']}, noise scale "
        f"{r['noise_scale']:g}, dt {r['dt']:g} s, duration {r['duration']:g} s; backstepping and "
        f"probability-gain control {sat}.", "",
        "| claim | paper | measured | criterion | holds | note |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    yes = {True: "yes", False: "**no**", None: "n/a"}
    cell = lambda text: str(text).replace("|", "\\|")   # noqa: E731 - |u| inside a table cell
    body = ["| " + " | ".join(cell(c[k]) for k in ("claim", "paper", "measured", "criterion")) +
            f" | {yes[c['holds']]} | {cell(c['note'])} |" for c in claims(run)]
    tail = ["", "Diverged paths (excluded from the statistics): " +
            ", ".join(f"{k} {n}" for k, n in r["diverged"].items()) + "."]
    return "\n".join(head + body + tail) + "\n"
