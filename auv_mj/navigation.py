"""Navigation: a Kalman filter on the kinematics that fuses the realistic sensors into the
vehicle's position and velocity, and the controller's inputs made from them.

State x = [p (NED position of the CB, m), v (NED velocity, m/s), b (accelerometer bias, body
FRD, m/s^2)], plus one clone of p per USBL ping still in flight. Per IMU sample (period T, the
specific force f the mean over it) with the attitude R from the AHRS (roll and pitch of the
attitude channel, the heading channel's psi):

    a = R (f - b) + g_ned,   p+ = p + T v + T^2/2 a,   v+ = v + T a,   b+ = b

linear in x once R is given, so the extended filter's Jacobians are exact and the filter is the
Kalman filter of this model. Updates: the DVL's body velocity R^T v, the pressure depth p_z,
and a USBL fix p(t_ping) that arrives `latency` s late, by state augmentation (stochastic
cloning): at the ping the filter copies p into the state, the copy is carried unchanged (with
its cross-covariances) and the late fix updates it, and through its correlation the present
state, exactly as a fix at the ping would have (one update, no re-propagation). A fix whose
normalised innovation exceeds the chi-square gate is rejected as an outlier; the filter starts
on three fixes that agree with one another, and doubts itself when three rejected ones do.

The sensor noise model is the scenario's `sensors.*` (the datasheet the integrator tunes from);
the process noise is the accelerometer's white noise and bias walk plus the gravity leak of the
attitude noise. Hand-written (about a hundred lines of the standard equations): filterpy's
KalmanFilter has a fixed state size, and cloning changes it with every ping in flight.
The gyro is not used here (the attitude comes from the AHRS): it feeds the controller's rates.
"""

from __future__ import annotations

import math

import numpy as np

from .frames import body_to_ned

# design choices of the filter (not sensor parameters): the prior before any fix, and the gate
PRIOR_POSITION_SD = 100.0       # m: position unknown until the first fix (launch without GPS)
PRIOR_VELOCITY_SD = 2.0         # m/s: the vehicle's speed range
PRIOR_ACCEL_BIAS_SD = 0.01      # m/s^2: turn-on bias class of a MEMS accelerometer (~1 mg)
GATE = 16.266                   # a fix whose NIS exceeds this is an outlier: the 0.999 quantile
                                # of chi-square with 3 degrees of freedom
MAX_CLONES = 8                  # pings in flight at most (older ones count as lost)
RELOCK = 3                      # after this many fixes in a row rejected, and agreeing with one
                                # another, the filter doubts itself


def _inv3(S: np.ndarray) -> np.ndarray:
    """Inverse of a 3 x 3 matrix by cofactors (np.linalg.inv costs ~10x more at this size)."""
    (a, b, c), (d, e, f), (g, h, i) = S.tolist()
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * A + b * B + c * C
    return np.array([[A, c * h - b * i, b * f - c * e],
                     [B, a * i - c * g, c * d - a * f],
                     [C, b * g - a * h, a * e - b * d]]) / det


# the two-sided 95 % interval of chi-square with 3 degrees of freedom: a consistent filter's
# position NEES lies inside it 95 % of the time
NEES_BOUNDS_3 = (0.2158, 9.3484)


def log_metrics(log: np.ndarray) -> dict:
    """The filter's position error |nav - truth| (3-D, over the rows from its first fix on) and
    its consistency (position NEES against NEES_BOUNDS_3), from a run's log."""
    from .logschema import COL
    ok = np.isfinite(log[:, COL["nav_x"]])
    if not ok.any():
        return {}
    e = np.linalg.norm(np.stack([log[ok, COL[f"nav_{a}"]] - log[ok, COL[a]] for a in "xyz"], axis=1), axis=1)
    nees = log[ok, COL["nav_nees"]]
    lo, hi = NEES_BOUNDS_3
    return {"nav_rms_error_m": float(np.sqrt(np.mean(e ** 2))), "nav_p95_error_m": float(np.percentile(e, 95)),
            "nav_max_error_m": float(e.max()), "nav_nees_mean": float(nees.mean()),
            "nav_nees_inside_95": float(np.mean((nees > lo) & (nees < hi))),
            "nav_nees_above_95": float(np.mean(nees >= hi))}


class NavFilter:
    """The filter itself: propagate with the IMU, update with DVL, depth and delayed fixes."""

    def __init__(self, sensors: dict, g: float, attitude_noise: float):
        imu, self.dvl, self.usbl = sensors["imu"], sensors["dvl"], sensors["usbl"]
        self.g = float(g)
        self.accel_density2 = imu["accel_noise"] ** 2
        self.bias_walk2 = imu["accel_bias_walk"] ** 2
        self.leak2 = (self.g * attitude_noise) ** 2       # roll/pitch noise tilts gravity
        self.heading_noise = sensors["heading"]["noise"]
        pr = sensors["pressure"]
        self.r_depth = pr["noise"] ** 2 + pr["resolution"] ** 2 / 12.0   # + uniform quantisation
        self.transponder = np.array(sensors["usbl"]["transponder"], float)
        self.gate = GATE
        self._T = None               # the period of the cached F and Q below
        self.x = np.zeros(9)
        self.P = np.diag([PRIOR_POSITION_SD ** 2] * 3 + [PRIOR_VELOCITY_SD ** 2] * 3
                         + [PRIOR_ACCEL_BIAS_SD ** 2] * 3)
        self.clones: list[float] = []    # ping time of each clone (state rows 9 + 3 i ...)
        self.n_fixes = self.n_rejected = self.n_relocks = 0
        self._streak: list = []          # (innovation, sd) of the fixes rejected in a row

    def propagate(self, f, R: np.ndarray, T: float) -> None:
        """Advance T s with the specific force f (body, m/s^2) and attitude R (body -> NED)."""
        if T <= 0.0:
            return
        x, P = self.x, self.P
        a = R @ (f - x[6:9])
        a[2] += self.g
        x[0:3] += T * x[3:6] + 0.5 * T * T * a
        x[3:6] += T * a
        if T != self._T:                  # F's constant part and Q: once per distinct period
            self._T = T
            self._F = np.eye(9)
            self._F[0:3, 3:6] = T * np.eye(3)
            q = self.accel_density2 * T + self.leak2 * T * T     # velocity increment variance
            I3 = np.eye(3)
            self._Q = np.block([[0.25 * T * T * q * I3, 0.5 * T * q * I3, 0 * I3],
                                [0.5 * T * q * I3, q * I3, 0 * I3],
                                [0 * I3, 0 * I3, self.bias_walk2 * T * I3]])
        F = self._F
        F[0:3, 6:9] = (-0.5 * T * T) * R
        F[3:6, 6:9] = -T * R
        P[0:9, :] = F @ P[0:9, :]
        P[:, 0:9] = P[:, 0:9] @ F.T
        P[0:9, 0:9] += self._Q

    def _update(self, idx: slice | None, H: np.ndarray | None, e: np.ndarray, Rm: np.ndarray,
                gate: bool = False) -> bool:
        """Kalman update with innovation e; H picks state rows idx (H None) or is a full
        row block over the state. Returns False if gated out."""
        P = self.P
        PHt = P[:, idx] if H is None else P @ H.T
        S = (PHt[idx] if H is None else H @ PHt) + Rm
        Sinv = _inv3(S)
        if gate and float(e @ Sinv @ e) > self.gate:
            return False
        K = PHt @ Sinv
        self.x += K @ e
        P -= K @ PHt.T
        self.P = 0.5 * (P + P.T)
        return True

    def update_depth(self, z: float) -> None:
        P = self.P
        S = P[2, 2] + self.r_depth
        k = P[:, 2] / S
        self.x += k * (z - self.x[2])
        P -= np.outer(k, P[2, :])
        self.P = 0.5 * (P + P.T)

    def update_dvl(self, u: np.ndarray, R: np.ndarray) -> None:
        """A DVL reading u (body velocity over ground) with attitude R."""
        v = self.x[3:6]
        speed = float(np.sqrt(v @ v))
        # the sensor's sd, plus the heading noise's rotation of the predicted body velocity
        r = (self.dvl["noise"] + self.dvl["noise_per_speed"] * speed) ** 2 + (speed * self.heading_noise) ** 2
        n = len(self.x)
        H = np.zeros((3, n))
        H[:, 3:6] = R.T
        self._update(None, H, u - R.T @ v, r * np.eye(3))

    def clone(self, t_ping: float) -> None:
        """A ping left now: carry the present position until its fix arrives."""
        if len(self.clones) == MAX_CLONES:
            self._drop(0)
        n = len(self.x)
        P = np.empty((n + 3, n + 3))
        P[:n, :n] = self.P
        P[n:, :n] = self.P[0:3, :]
        P[:n, n:] = self.P[:, 0:3]
        P[n:, n:] = self.P[0:3, 0:3]
        self.P = P
        self.x = np.concatenate([self.x, self.x[0:3]])
        self.clones.append(t_ping)

    def _drop(self, i: int) -> None:
        keep = np.r_[0:9 + 3 * i, 12 + 3 * i:len(self.x)]
        self.x, self.P = self.x[keep], self.P[np.ix_(keep, keep)]
        del self.clones[i]

    def update_fix(self, z: np.ndarray, t_ping: float) -> bool:
        """The fix of the ping at t_ping. Clones of older pings are dropped (their fixes were
        lost). Returns whether the fix was used (False: no clone, or an outlier)."""
        while self.clones and self.clones[0] < t_ping - 1e-9:
            self._drop(0)
        if not self.clones or abs(self.clones[0] - t_ping) > 1e-9:
            return False
        j = 9
        p = self.x[j:j + 3]
        # the fix's sd at the estimated position (before acquisition, at the fix's own)
        where = p if self.n_fixes else z
        sd = self.usbl["noise_a"] + self.usbl["noise_b"] * float(np.linalg.norm(where - self.transponder))
        R = sd * sd * np.eye(3)
        e = z - p
        if not self.n_fixes:
            # acquisition: the first fixes taken are RELOCK that agree with one another (a
            # single one may be an outlier, and nothing before it could gate it), as their mean
            # offset from the dead-reckoned track (the DVL keeps that track's drift between
            # them far below a fix's noise)
            self._streak.append((e, sd))
            ok = self._agreeing()
            if ok:
                last = self._streak[-RELOCK:]
                e = sum(x for x, _ in last) / RELOCK
                var = sum(s * s for _, s in last) / RELOCK ** 2
                self._update(slice(j, j + 3), None, e, var * np.eye(3))
        else:
            ok = self._update(slice(j, j + 3), None, e, R, gate=True)
        if not ok and self.n_fixes:
            self._streak.append((e, sd))
            if self._agreeing():
                # fixes in a row that disagree with the filter but agree with one another: more
                # likely the filter is off (e.g. it started on an outlier) than all of them. Its
                # track may be off by a constant: that offset's prior added to p and every
                # clone, the fix taken ungated.
                self._relock()
                ok = self._update(slice(j, j + 3), None, z - self.x[j:j + 3], R)
        if ok:
            self._streak = []
        self._drop(0)
        self.n_rejected += not ok and self.n_fixes > 0
        self.n_fixes += ok
        return ok

    def _relock(self) -> None:
        n = len(self.x)
        G = np.zeros((n, 3))
        for j in range(0, n, 3):
            if j != 3 and j != 6:             # p and the clones, not v and b
                G[j:j + 3] = np.eye(3)
        self.P += PRIOR_POSITION_SD ** 2 * (G @ G.T)
        self.n_relocks += 1

    def _agreeing(self) -> bool:
        """The last RELOCK rejected fixes point to one offset (each within the gate of their mean)."""
        last = self._streak[-RELOCK:]
        if len(last) < RELOCK:
            return False
        mean = sum(e for e, _ in last) / RELOCK
        return all(float((e - mean) @ (e - mean)) < self.gate * sd * sd for e, sd in last)


class Navigation:
    """The filter run on a sensor suite's realistic channels, and the controller's inputs."""

    def __init__(self, sc: dict, g: float):
        sen = sc["sensors"]
        self.estimator = sc["controller"]["estimator"]
        self.filter = NavFilter(sen, g, sen["attitude"]["noise"])
        self.t = None               # time of the filter's state (s)
        self.R = None

    @property
    def ready(self) -> bool:
        """The filter has acquired its position (its first fixes taken)."""
        return self.filter.n_fixes > 0

    def update(self, t: float, sensors) -> None:
        """After the suite sampled at t: propagate and apply what is new."""
        c = sensors.channels
        imu, dvl, pr, usbl = c["imu"], c["dvl"], c["pressure"], c["usbl"]
        if not (imu.fresh or dvl.fresh or pr.fresh or usbl.fresh or usbl.pinged):
            return
        att, psi = c["attitude"].value, c["heading"].value
        if att is None or psi is None or imu.value is None:
            return
        R = np.array(body_to_ned(float(att[0]), float(att[1]), float(psi[0]))).reshape(3, 3)
        f = self.filter
        if self.t is not None:
            f.propagate(imu.value[3:6], R if imu.fresh else self.R, round(t - self.t, 9))
        self.t, self.R = t, R
        if usbl.pinged:
            f.clone(t)
        if dvl.fresh:
            f.update_dvl(dvl.value, R)
        if pr.fresh:
            f.update_depth(float(pr.value[0]))
        if usbl.fresh:
            f.update_fix(usbl.value, usbl.ping)

    def estimate(self, t: float) -> tuple[list, list]:
        """Position and velocity (NED) at t, from the filter's state at self.t."""
        x = self.filter.x
        dt = t - self.t
        v = x[3:6].tolist()
        return [x[0] + v[0] * dt, x[1] + v[1] * dt, x[2] + v[2] * dt], v

    def controller_inputs(self, t: float, readings: dict, stamps: dict) -> tuple[dict, dict, tuple | None]:
        """(readings, stamps, nav) for Autopilot.step: the realistic channels in the places of the
        ideal ones (position: the USBL fix, depth: pressure, psi: heading, rates: the gyro,
        velocity: the DVL's body velocity over ground), or,
        with a filter estimator, the filter's position as the fix at every call; nav the law's
        (position, velocity) from the filter (velocity None: the observer's)."""
        att, hdg, imu = readings["attitude"], readings["heading"], readings["imu"]
        r = {"attitude": None if att is None or hdg is None else np.array([att[0], att[1], hdg[0]]),
             "angular_rate": None if imu is None else imu[0:3]}
        s = {"attitude": stamps["attitude"], "angular_rate": stamps["imu"]}
        # the DVL's own reading, body FRD over ground, for the autopilot's current filter
        r["velocity"], s["velocity"] = readings["dvl"], stamps["dvl"]
        if self.estimator == "observer":
            usbl = readings["usbl"]
            r["position"], r["depth"] = (None if usbl is None else usbl[0:2]), readings["pressure"]
            s["position"], s["depth"] = stamps["usbl"], stamps["pressure"]
            return r, s, None
        if not self.ready:
            r["position"] = r["depth"] = None
            return r, s, None
        p, v = self.estimate(t)
        r["position"], r["depth"] = np.array(p[0:2]), np.array(p[2:3])
        s["position"] = s["depth"] = t
        return r, s, (p, v if self.estimator == "filter" else None)

    def log_values(self, t: float, eta) -> list:
        """nav_x .. nav_vz, nav_sx .. nav_sz, nav_nees at t (NaN before the first fix)."""
        if not self.ready:
            return [math.nan] * 10
        p, v = self.estimate(t)
        Pp = self.filter.P[0:3, 0:3]
        e = [eta[0] - p[0], eta[1] - p[1], eta[2] - p[2]]
        W = _inv3(Pp).tolist()
        nees = sum(e[i] * W[i][j] * e[j] for i in range(3) for j in range(3))
        return [*p, *v, *(math.sqrt(Pp[i, i]) for i in range(3)), nees]
