"""PID baseline on the measured output y (the paper's Figures 9-10), with anti-windup.

    u = clip(kp e + ki int(e) + kd d_f, -u_max, u_max),   e = setpoint - y

* The derivative acts on the measurement, not on e (no kick when the setpoint changes), through a
  first-order filter of time constant `derivative_tau` (backward Euler), because y carries the
  plant's Brownian component and a raw difference quotient of it is pure noise at small dt.
* Anti-windup by clamping (conditional integration): the integral is frozen while the output is
  saturated and the error would drive it further into saturation.
* The first step takes the derivative as 0 (no history).

The paper gives no PID gains; the scenario's choice and its reason are in
scenarios/paper_example.toml. State arrays take the shape of y (scalar, (3,), (N,), (N, 3)).
"""

from __future__ import annotations

import numpy as np


class PID:
    def __init__(self, kp, ki, kd, u_max=np.inf, derivative_tau=0.05, setpoint=0.0):
        if derivative_tau < 0:
            raise ValueError("derivative_tau must be >= 0")
        self.kp, self.ki, self.kd = (np.asarray(v, float) for v in (kp, ki, kd))
        self.u_max = np.asarray(u_max, float)
        self.derivative_tau = float(derivative_tau)
        self.setpoint = np.asarray(setpoint, float)
        self.reset()

    def reset(self) -> None:
        self.integral = None
        self.derivative = None
        self._y_prev = None

    def step(self, y, dt: float):
        y = np.asarray(y, float)
        e = self.setpoint - y
        if self._y_prev is None:
            self.integral = np.zeros_like(e)
            self.derivative = np.zeros_like(e)
        else:
            raw = -(y - self._y_prev) / dt
            a = dt / (self.derivative_tau + dt)
            self.derivative = self.derivative + a * (raw - self.derivative)
        self._y_prev = y
        u_free = self.kp * e + self.ki * self.integral + self.kd * self.derivative
        u = np.clip(u_free, -self.u_max, self.u_max)
        winding = (u != u_free) & (np.sign(e) == np.sign(u_free))
        self.integral = np.where(winding, self.integral, self.integral + e * dt)
        return u
