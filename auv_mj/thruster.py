"""Thruster and fin actuation limits between a controller's command and MuJoCo's actuators.

The thrust's first-order lag (time constant thrust_tau) is MuJoCo's own `filterexact` actuator
dynamics (models/torpedo.xml); this module adds what MuJoCo's position servos lack: the gimbal
slew-rate limit (the servo set-point moves toward the command at most gimbal_rate_max), and the
thrust, gimbal and fin range limits. It runs every physics step.
"""

from __future__ import annotations

from .control.allocation import ActuatorCommand


class Thruster:
    def __init__(self, physics):
        self.phys = physics
        p = physics.params
        self.tmin, self.tmax = p["thrust_min"], p["thrust_max"]
        self.gmax = (p["gimbal_yaw_max"], p["gimbal_pitch_max"])
        self.rate = p["gimbal_rate_max"]
        self.setpoint = [0.0, 0.0]       # gimbal servo set-points (yaw, pitch), rad
        self._last = None                # the command last applied

    def apply(self, cmd: ActuatorCommand, dt: float) -> None:
        d, idx = self.phys.data, self.phys.idx
        if cmd is not self._last:        # a new command: thrust and fin servo commands
            self._last = cmd
            d.ctrl[idx.act_thrust] = min(self.tmax, max(self.tmin, cmd.thrust))
            self.phys.set_fins(cmd.fins)
            self._targets = [min(g, max(-g, a)) for g, a in zip(self.gmax, (cmd.gimbal_yaw, cmd.gimbal_pitch))]
        if self.setpoint == self._targets:
            return
        step = self.rate * dt
        for k in (0, 1):                 # gimbal set-points slew toward the command
            sp = self.setpoint[k]
            err = self._targets[k] - sp
            if err:
                sp += min(step, max(-step, err))
                self.setpoint[k] = sp
                d.ctrl[idx.act_gimbal[k]] = sp

    @property
    def thrust(self) -> float:
        """The thrust now produced (after the lag), N."""
        return float(self.phys.data.act[0])
