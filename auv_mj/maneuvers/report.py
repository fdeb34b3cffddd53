"""What a manoeuvre writes: results.json (the standard keys), report.md and figures/*.png."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .procedures import RESULT_KEYS, Outcome  # noqa: E402

# name, unit, ITTC/IMO definition (as computed in auv_mj/maneuvers/ittc.py)
DEFINITIONS = {
    "advance_m": ("advance", "m", "distance along the approach course from the rudder execute to 90 deg heading change"),
    "transfer_m": ("transfer", "m", "distance perpendicular to the approach course at 90 deg heading change"),
    "tactical_diameter_m": ("tactical diameter", "m", "distance perpendicular to the approach course at 180 deg heading change"),
    "steady_turning_diameter_m": ("steady turning diameter", "m", "diameter of the circle fitted to the track over the full turn after 360 deg heading change"),
    "speed_loss_fraction": ("speed loss", "-", "1 - U_steady / U_approach, U = sqrt(u^2 + v^2) in the steady turn"),
    "drift_angle_deg": ("drift angle", "deg", "|atan2(v, u)| at the CB in the steady turn"),
    "first_overshoot_deg": ("first overshoot angle", "deg", "heading change beyond the switching heading after the first counter-rudder"),
    "second_overshoot_deg": ("second overshoot angle", "deg", "the same after the second counter-rudder"),
    "first_overshoot_time_s": ("first overshoot time", "s", "from the first counter-rudder execute to the heading extreme (time to check yaw)"),
    "residual_yaw_rate_deg_s": ("residual yaw rate after pull-out", "deg/s", "mean |r| over the last 10 s after the rudder returned to zero, port and starboard averaged"),
    "loop_width_deg": ("spiral loop width", "deg", "distance between the rudder angles at which r changes sign on the descending and ascending sweeps"),
    "rise_time_s": ("depth step rise time", "s", "10 % to 90 % of the commanded depth change"),
    "overshoot_m": ("depth step overshoot", "m", "largest depth beyond the new reference"),
    "speed_m_s": ("approach speed", "m/s", "speed of the trimmed straight run (speed trial: the steady speed at the top thrust)"),
    "rudder_deg": ("rudder angle", "deg", "rudder (zig-zag, turn, pull-out) or sweep limit (spiral); > 0 turns to starboard"),
    "thrust_N": ("thrust", "N", "constant axial thrust of the run (speed trial: the top setting)"),
}


def write(out: Path, outcome: Outcome, settings, wall_s: float) -> list[Path]:
    """Write results.json, extra.json, report.md and figures into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    res = {k: outcome.results[k] for k in RESULT_KEYS}
    (out / "results.json").write_text(json.dumps(res, indent=2) + "\n")
    (out / "details.json").write_text(json.dumps(
        {"maneuver": outcome.name, "label": outcome.label, "extra": outcome.extra,
         "settings": _settings_dict(settings), "wall_time_s": wall_s}, indent=2,
        default=_jsonable) + "\n")
    figs = _figures(out / "figures", outcome)
    (out / "report.md").write_text(_report_md(outcome, settings, figs, out, wall_s))
    return figs


def _jsonable(x):
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(type(x))


def _settings_dict(s) -> dict:
    from dataclasses import asdict
    return asdict(s)


def _fmt(x) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        return f"{x:.4g}"
    return str(x)


def _report_md(o: Outcome, s, figs, out: Path, wall_s: float) -> str:
    lines = [f"# {o.name.replace('_', ' ')}: {o.label}", ""]
    lines.append(f"Approach speed {o.speed:g} m/s, depth {s.depth:g} m, physics step {s.dt:g} s, "
                 f"{s.damping.replace('_', '-')} damping"
                 + (f", vehicle overrides {s.params}" if s.params else "")
                 + f"; {wall_s:.1f} s of computing.")
    lines.append("")
    lines.append("| result | value | unit | definition |")
    lines.append("|---|---|---|---|")
    for k in RESULT_KEYS:
        v = o.results[k]
        if v is None:
            continue
        name, unit, d = DEFINITIONS[k]
        lines.append(f"| {name} (`{k}`) | {_fmt(v)} | {unit} | {d} |")
    lines.append("")
    scalars = {k: v for k, v in o.extra.items() if not isinstance(v, (list, dict))}
    if scalars:
        lines.append("Further quantities: " + ", ".join(f"{k} = {_fmt(v)}" for k, v in scalars.items())
                     + ".")
        lines.append("")
    for note in notes(o):
        lines.append(f"- {note}")
    if notes(o):
        lines.append("")
    for f in figs:
        lines.append(f"![{f.stem}]({f.relative_to(out).as_posix()})")
    lines.append("")
    return "\n".join(lines)


def notes(o: Outcome) -> list[str]:
    """Plain statements about what a result means when the run did not behave as the procedure
    expects of a stable vehicle."""
    n = []
    e, r = o.extra, o.results
    if o.name == "zigzag" and not e.get("yaw_checked", True):
        n.append(f"The counter-rudder ({abs(o.angle):g} deg) did not check the yaw: the vehicle "
                 "kept turning the first way, so the overshoots are undefined (n/a). This is the "
                 "behaviour of a directionally unstable vehicle whose spiral loop is wider than "
                 "the rudder angle.")
    if o.name == "pullout" and r["residual_yaw_rate_deg_s"] is not None:
        if r["residual_yaw_rate_deg_s"] > 0.05:
            n.append("A non-zero residual yaw rate after pull-out means the straight run is not "
                     "stable: the vehicle stays in a turn with the rudder amidships.")
        else:
            n.append("The yaw rate decays to zero after pull-out: directionally stable here.")
    if o.name == "spiral" and r["loop_width_deg"] is not None:
        if e.get("down_crossing_deg") is None or e.get("up_crossing_deg") is None:
            n.append("On at least one sweep the yaw rate never changed sign: the hysteresis loop "
                     "is wider than the sweep, and loop_width_deg is the sweep's full range, a "
                     "lower bound.")
        if "reverse_rudder_deg" in e:
            n.append("The reverse spiral (yaw-rate loop on the rudder) traces the branch the "
                     "direct spiral jumps over; where it reports the rudder at its limit, the rate "
                     "commanded could not be held.")
    if o.name == "depth_step":
        n.append("The depth step is flown by the depth-hold autopilot (pitch command from the "
                 "depth error, planes from the pitch error and rate; gains in details.json): it "
                 "measures the vehicle with that autopilot.")
    return n


def _mark(ax, x, y, text):
    ax.plot([x], [y], "o", ms=4, color="C3")
    ax.annotate(text, (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8)


def _figures(d: Path, o: Outcome) -> list[Path]:
    d.mkdir(parents=True, exist_ok=True)
    paths = []

    def save(fig, name):
        p = d / f"{name}.png"
        fig.tight_layout()
        fig.savefig(p)
        plt.close(fig)
        paths.append(p)

    if o.name in ("turning_circle", "zigzag", "pullout"):
        fig, ax = plt.subplots(figsize=(6, 6), dpi=80)
        for label, rec in o.runs.items():
            ax.plot(rec.eta[:, 1], rec.eta[:, 0], lw=1, label=label)
        if o.name == "turning_circle":
            rec = o.runs["turn"]
            k0 = int(np.searchsorted(rec.t, o.extra["t_execute_s"]))
            x0, y0 = rec.eta[k0, 0], rec.eta[k0, 1]
            _mark(ax, y0, x0, "execute")
            dpsi = np.degrees(np.abs(rec.psi - rec.psi[k0]))
            p0 = rec.psi[k0]
            ex, ey = np.cos(p0), np.sin(p0)                     # approach course (north, east)
            sense = 1.0 if rec.psi[-1] >= p0 else -1.0
            nx, ny = -ey * sense, ex * sense                    # towards the turn
            r = o.results
            adv, tra, tac = r["advance_m"], r["transfer_m"], r["tactical_diameter_m"]
            if adv is not None:
                ax.plot([y0, y0 + adv * ey], [x0, x0 + adv * ex], "k--", lw=0.8)
                ax.plot([y0 + adv * ey, y0 + adv * ey + tra * ny],
                        [x0 + adv * ex, x0 + adv * ex + tra * nx], "k:", lw=0.8)
                ax.annotate("advance", (y0 + 0.5 * adv * ey, x0 + 0.5 * adv * ex), fontsize=7)
            if tac is not None and dpsi.max() >= 180:
                k = int(np.searchsorted(dpsi, 180))
                al = (rec.eta[k, 0] - x0) * ex + (rec.eta[k, 1] - y0) * ey
                bx, by = x0 + al * ex, y0 + al * ey              # on the approach course line
                ax.plot([by, by + tac * ny], [bx, bx + tac * nx], "g--", lw=0.8)
                ax.annotate("tactical diameter", (by + 0.5 * tac * ny, bx + 0.5 * tac * nx),
                            fontsize=7, color="g")
            for ang in (90, 180):
                k = int(np.searchsorted(dpsi, ang)) if dpsi.max() >= ang else None
                if k is not None and k < len(rec.t):
                    _mark(ax, rec.eta[k, 1], rec.eta[k, 0], f"{ang} deg")
            D = r["steady_turning_diameter_m"]
            if D is not None:
                from .ittc import fit_circle
                sel = (dpsi >= 360) & (dpsi <= 720)
                xc, yc, R = fit_circle(rec.eta[sel, 0], rec.eta[sel, 1])
                th = np.linspace(0, 2 * np.pi, 200)
                ax.plot(yc + R * np.sin(th), xc + R * np.cos(th), "r-", lw=0.6, alpha=0.7,
                        label=f"steady circle D = {D:.3g} m")
            txt = "\n".join(f"{DEFINITIONS[k][0]}: {_fmt(r[k])} {DEFINITIONS[k][1]}"
                            for k in ("advance_m", "transfer_m", "tactical_diameter_m",
                                      "steady_turning_diameter_m", "speed_loss_fraction",
                                      "drift_angle_deg"))
            ax.text(0.02, 0.98, txt, transform=ax.transAxes, va="top", fontsize=8,
                    bbox=dict(fc="white", alpha=0.8))
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
        ax.set_aspect("equal", "datalim")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
        ax.set_title(f"{o.label}: track")
        save(fig, "trajectory")

        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), dpi=80, sharex=True)
        for label, rec in o.runs.items():
            a1.plot(rec.t, np.degrees(rec.psi), lw=1, label=f"heading ({label})")
            a2.plot(rec.t, rec.rudder, lw=1, label=f"rudder ({label})")
            a2.plot(rec.t, np.degrees(rec.nu[:, 5]), lw=0.8, ls="--", label=f"yaw rate deg/s ({label})")
        if o.name == "zigzag":
            b = o.extra["switch_deg"]
            for y in (b, -b):
                a1.axhline(y, color="k", lw=0.5, ls=":")
        a1.set_ylabel("heading psi (deg)")
        a2.set_ylabel("rudder (deg, > 0 stbd)")
        a2.set_xlabel("t (s)")
        for a in (a1, a2):
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
        save(fig, "heading_rudder")

    if o.name == "spiral":
        e = o.extra
        fig, ax = plt.subplots(figsize=(7, 5), dpi=80)
        dd, rr = np.array(e["direct_rudder_deg"]), np.array(e["direct_yaw_rate_deg_s"])
        nd = (len(dd) + 1) // 2
        ax.plot(dd[:nd], rr[:nd], "v-", label="direct spiral, rudder decreasing")
        ax.plot(dd[nd - 1:], rr[nd - 1:], "^-", label="direct spiral, rudder increasing")
        if rr.min() > 0 or rr.max() < 0:       # the sweep never left its first branch
            ax.plot(-dd, -rr, ":", color="0.5",
                    label="the other branch (mirror image: the vehicle is port-starboard symmetric)")
        if "reverse_rudder_deg" in e:
            ax.plot(e["reverse_rudder_deg"], e["reverse_yaw_rate_deg_s"], "ks--", ms=4,
                    label="reverse spiral (rate held)")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlabel("rudder (deg, > 0 starboard)")
        ax.set_ylabel("steady yaw rate r (deg/s)")
        ax.set_title(f"r-delta curve, loop width {_fmt(o.results['loop_width_deg'])} deg")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, "r_delta")
        rec = o.runs["direct"]
        fig, ax = plt.subplots(figsize=(8, 3.5), dpi=80)
        ax.plot(rec.t, rec.rudder, lw=1, label="rudder (deg)")
        ax.plot(rec.t, np.degrees(rec.nu[:, 5]), lw=1, label="yaw rate (deg/s)")
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, "heading_rudder")

    if o.name == "depth_step":
        rec = o.runs["step"]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), dpi=80, sharex=True)
        a1.plot(rec.t, rec.eta[:, 2], label="depth z")
        a1.plot(rec.t, rec.z_ref, "k--", lw=0.8, label="reference")
        a1.invert_yaxis()
        a1.set_ylabel("depth (m)")
        a1.set_title(f"rise time {_fmt(o.results['rise_time_s'])} s, overshoot "
                     f"{_fmt(o.results['overshoot_m'])} m")
        a2.plot(rec.t, rec.plane, label="stern planes (deg)")
        a2.plot(rec.t, np.degrees(rec.eta[:, 4]), label="pitch (deg)")
        a2.set_xlabel("t (s)")
        for a in (a1, a2):
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        save(fig, "depth")

    if o.name == "speed_trial":
        e = o.extra
        T, U = np.array(e["thrust_N"]), np.array(e["steady_speed_m_s"])
        fig, ax = plt.subplots(figsize=(6, 4), dpi=80)
        ax.plot(U, T, "o", label="steady speed at each thrust")
        uu = np.linspace(0, U.max() * 1.05, 50)
        ax.plot(uu, -e["fitted_X_uu"] * uu ** 2, "--", lw=0.8,
                label=f"T = {-e['fitted_X_uu']:.3g} U^2 (fit)")
        ax.set_xlabel("speed U (m/s)")
        ax.set_ylabel("thrust (N)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, "speed_thrust")
    return paths


def suite_md(outcomes, wall: dict, total_s: float) -> str:
    """The index of a multi-manoeuvre run: one row per manoeuvre with its headline results."""
    lines = ["# Manoeuvre suite", "", f"{len(outcomes)} manoeuvres in {total_s:.1f} s.", "",
             "| manoeuvre | results | folder |", "|---|---|---|"]
    for o in outcomes:
        got = ", ".join(f"{k} = {_fmt(v)}" for k, v in o.results.items()
                        if v is not None and k not in ("speed_m_s", "thrust_N"))
        lines.append(f"| {o.label} | {got} | [{o.label}]({o.label}/report.md) |")
    lines.append("")
    return "\n".join(lines)

