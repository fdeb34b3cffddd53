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
        self.last = None                 # the command last applied
        self.idle = False                # last applied and the gimbal at its target: apply()
                                         # would do nothing (a caller may skip it then)

    def apply(self, cmd: ActuatorCommand, dt: float) -> None:
        d, idx = self.phys.data, self.phys.idx
        if cmd is not self.last:         # a new command: thrust and fin servo commands
            self.last = cmd
            d.ctrl[idx.act_thrust] = min(self.tmax, max(self.tmin, cmd.thrust))
            self.phys.set_fins(cmd.fins)
            gy, gp = self.gmax
            self._targets = [min(gy, max(-gy, cmd.gimbal_yaw)), min(gp, max(-gp, cmd.gimbal_pitch))]
        sp, tg = self.setpoint, self._targets
        if sp == tg:
            self.idle = True
            return
        self.idle = False
        step = self.rate * dt
        for k in (0, 1):                 # gimbal set-points slew toward the command
            err = tg[k] - sp[k]
            if err:
                # the last bit lands exactly (sp + (tg - sp) can miss tg by an ulp)
                sp[k] = sp[k] + step if err > step else (sp[k] - step if err < -step else tg[k])
                d.ctrl[idx.act_gimbal[k]] = sp[k]

    @property
    def thrust(self) -> float:
        """The thrust now produced (after the lag), N."""
        return float(self.phys.data.act[0])
