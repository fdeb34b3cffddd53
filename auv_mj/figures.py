"""PNG figures of a vehicle run, for people who will not open a viewer."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .frames import wrap_angle  # noqa: E402
from .recording import columns_of  # noqa: E402


def write(out: Path, result) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    c = columns_of(result.log)
    t = c["t"]
    name = result.scenario["name"]
    kind = result.scenario["controller"]["kind"]
    paths = []

    fig, ax = plt.subplots(figsize=(8, 4), dpi=80)
    for axis in "xyz":
        ax.plot(t, c[f"err_{axis}"], lw=0.8, label=f"{axis} - {axis}_ref")
    ax.plot(t, c["err_norm"], "k", lw=1.2, label="|error|")
    ts = result.metrics.get("settling_time_s")
    if ts is not None:
        ax.axvline(ts, color="grey", ls="--", lw=0.8, label=f"settled {ts:.1f} s")
    ax.set(xlabel="time (s)", ylabel="position error (m, NED)", title=f"{name}: position error ({kind})")
    ax.legend(fontsize=8, ncol=5)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "position_error.png"))

    fig, axes = plt.subplots(2, 3, figsize=(11, 5), dpi=80, sharex=True)
    for i, axis in enumerate("xyz"):
        axes[0, i].plot(t, c[axis], "k", lw=1.0, label="true")
        axes[0, i].plot(t, c[f"{axis}_hat"], "C1", lw=0.8, label="observer")
        axes[0, i].plot(t, c[f"{axis}_ref"], "C2--", lw=0.8, label="reference")
        axes[0, i].set(ylabel=f"{axis} (m)")
        v_true = _ned_velocity(c, axis)
        axes[1, i].plot(t, v_true, "k", lw=1.0, label="true")
        axes[1, i].plot(t, c[f"v{axis}_hat"], "C1", lw=0.8, label="observer")
        axes[1, i].set(xlabel="time (s)", ylabel=f"v{axis} (m/s)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"{name}: high-gain observer estimates vs truth (NED)")
    paths.append(_save(fig, out / "estimates.png"))

    fig, axes = plt.subplots(3, 1, figsize=(8, 6), dpi=80, sharex=True)
    axes[0].plot(t, c["thrust_cmd"], "C0", lw=0.6, label="command")
    axes[0].plot(t, c["thrust"], "k", lw=1.0, label="produced")
    axes[0].set(ylabel="thrust (N)")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, wrap_angle(c["gimbal_yaw"]), lw=0.8, label="gimbal yaw (wrapped)")
    axes[1].plot(t, c["gimbal_pitch"], lw=0.8, label="gimbal pitch")
    axes[1].plot(t, 0.5 * (c["rudder_upper"] + c["rudder_lower"]), lw=0.8, label="rudder (mean)")
    axes[1].plot(t, 0.5 * (c["plane_port"] + c["plane_starboard"]), lw=0.8, label="planes (mean)")
    axes[1].set(ylabel="angle (rad)")
    axes[1].legend(fontsize=8, ncol=4)
    axes[2].step(t, c["xi"], where="post", lw=0.6, label="xi")
    axes[2].plot(t, c["P"], lw=1.0, label="P")
    m = result.metrics
    axes[2].set(xlabel="time (s)", ylabel="gate",
                title=f"duty cycle {m['duty_cycle']:.2f}, saturated {m['saturation_fraction']:.2f} of periods")
    axes[2].legend(fontsize=8)
    fig.suptitle(f"{name}: thrust, actuators and duty ({kind})")
    paths.append(_save(fig, out / "thrust_and_duty.png"))
    return paths


def _ned_velocity(c, axis):
    # finite difference of the logged true position: the NED velocity the observer estimates
    return np.gradient(c[axis], c["t"]) if len(c["t"]) > 1 else np.zeros_like(c["t"])


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
