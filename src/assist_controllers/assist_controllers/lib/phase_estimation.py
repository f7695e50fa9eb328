"""Gait phase as time since heel strike over the mean of the last strides.

The estimator used with time-based exoskeleton profiles (e.g. Jackson & Collins
2015, J Appl Physiol 119:541-557; Zhang et al. 2017, Science 356:1280-1284):
phase = (t − t_last_heel_strike) / mean(last N stride durations), per leg, clipped
to [0, 1] (a stride that overruns holds the phase at 1, where profiles are zero).

Heel-strike detectors (per leg, one call per tick):

* :class:`SimHeelStrike` — the walker's own ``sensors.heel_strike`` (ground truth).
* :class:`GrfHeelStrike` — device-like: vertical GRF rising above ``on_threshold_n``,
  re-armed only after it fell below ``off_threshold_n`` (hysteresis against contact
  chatter), with a minimum time between strikes.
* :class:`ShankGyroHeelStrike` — device-like, as a shank gyroscope would see it: the
  shank's sagittal angular velocity is derived from ``WalkerSensors`` as
  ω_shank = ω_hip − ω_knee − trunk_pitch_rate (forward swing positive; assumes the
  hip angle is measured between trunk and thigh, as in Geyer & Herr 2010). Heel strike
  is the first downward zero crossing after a mid-swing peak above a threshold, which
  fires at the end of terminal swing, i.e. a few tens of ms before ground-truth contact.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from geyer_sim.model.sensors import JOINT_NAMES, WalkerSensors

_HIP = [JOINT_NAMES.index("left_hip"), JOINT_NAMES.index("right_hip")]
_KNEE = [JOINT_NAMES.index("left_knee"), JOINT_NAMES.index("right_knee")]


class SimHeelStrike:
    """Heel strikes as flagged by the walker (ground-truth contact onset)."""

    def reset(self) -> None:
        pass

    def update(self, sensors: WalkerSensors) -> np.ndarray:
        return np.asarray(sensors.heel_strike, dtype=bool).copy()


class GrfHeelStrike:
    """Vertical GRF threshold crossing with hysteresis (force-plate/insole style)."""

    def __init__(
        self, on_threshold_n: float = 50.0, off_threshold_n: float = 20.0, min_interval_s: float = 0.3
    ) -> None:
        if not 0.0 <= off_threshold_n < on_threshold_n:
            raise ValueError("need 0 <= off_threshold_n < on_threshold_n")
        self.on_threshold_n = on_threshold_n
        self.off_threshold_n = off_threshold_n
        self.min_interval_s = min_interval_s
        self.reset()

    def reset(self) -> None:
        self._armed = np.ones(2, dtype=bool)
        self._last_s = np.full(2, -np.inf)

    def update(self, sensors: WalkerSensors) -> np.ndarray:
        fy = np.asarray(sensors.grf_n, dtype=float)[:, 1]
        t = float(sensors.time_s)
        strike = self._armed & (fy > self.on_threshold_n) & (t - self._last_s >= self.min_interval_s)
        self._armed &= ~strike
        self._armed |= fy < self.off_threshold_n
        self._last_s[strike] = t
        return strike


def shank_angular_velocity_rad_s(sensors: WalkerSensors) -> np.ndarray:
    """(2,) sagittal shank angular velocity, forward swing positive (see module doc)."""
    v = np.asarray(sensors.joint_velocity_rad_s, dtype=float)
    return v[_HIP] - v[_KNEE] - float(sensors.trunk_pitch_rate_rad_s)


class ShankGyroHeelStrike:
    """Shank-gyroscope heel strike: zero crossing after the mid-swing velocity peak."""

    def __init__(self, swing_peak_threshold_rad_s: float = 2.0, min_interval_s: float = 0.3) -> None:
        self.swing_peak_threshold_rad_s = swing_peak_threshold_rad_s
        self.min_interval_s = min_interval_s
        self.reset()

    def reset(self) -> None:
        self._in_swing = np.zeros(2, dtype=bool)
        self._last_s = np.full(2, -np.inf)

    def update(self, sensors: WalkerSensors) -> np.ndarray:
        w = shank_angular_velocity_rad_s(sensors)
        t = float(sensors.time_s)
        self._in_swing |= w > self.swing_peak_threshold_rad_s
        strike = self._in_swing & (w <= 0.0) & (t - self._last_s >= self.min_interval_s)
        self._in_swing &= ~strike
        self._last_s[strike] = t
        return strike


HEEL_STRIKE_DETECTORS = {"sim": SimHeelStrike, "grf": GrfHeelStrike, "shank_gyro": ShankGyroHeelStrike}


class StridePhaseEstimator:
    """Per-leg gait phase in [0, 1] from heel strikes (NaN until one stride is known).

    Strides shorter than ``min_stride_s`` or longer than ``max_stride_s`` (detection
    glitches, stops) restart the timing but are not averaged in.
    """

    def __init__(
        self,
        n_strides: int = 3,
        detector: SimHeelStrike | GrfHeelStrike | ShankGyroHeelStrike | None = None,
        min_stride_s: float = 0.4,
        max_stride_s: float = 3.0,
    ) -> None:
        if n_strides < 1:
            raise ValueError("n_strides must be >= 1")
        self.n_strides = n_strides
        self.detector = detector if detector is not None else SimHeelStrike()
        self.min_stride_s = min_stride_s
        self.max_stride_s = max_stride_s
        self.reset()

    def reset(self) -> None:
        self.detector.reset()
        self._last_strike_s = np.full(2, np.nan)
        self._strides: list[deque[float]] = [deque(maxlen=self.n_strides) for _ in range(2)]
        self._mean_stride_s = self.mean_stride_s()

    def mean_stride_s(self) -> np.ndarray:
        return np.array([np.mean(s) if s else np.nan for s in self._strides])

    def heel_strike(self, leg: int, time_s: float) -> None:
        """Register a heel strike of ``leg`` at ``time_s``."""
        last = self._last_strike_s[leg]
        if np.isfinite(last):
            stride = time_s - last
            if self.min_stride_s <= stride <= self.max_stride_s:
                self._strides[leg].append(stride)
                self._mean_stride_s = self.mean_stride_s()
        self._last_strike_s[leg] = time_s

    def update(self, sensors: WalkerSensors) -> np.ndarray:
        """(2,) phase fraction of the stride of each leg; NaN while unknown."""
        t = float(sensors.time_s)
        strikes = self.detector.update(sensors)
        for leg in range(2):
            if strikes[leg]:
                self.heel_strike(leg, t)
        return self.phase(t)

    def phase(self, time_s: float) -> np.ndarray:
        # per leg in Python floats: the same IEEE arithmetic as the array form, 10× cheaper
        out = np.empty(2)
        for leg in range(2):
            last, mean = float(self._last_strike_s[leg]), float(self._mean_stride_s[leg])
            raw = (time_s - last) / mean if math.isfinite(last) and math.isfinite(mean) else math.nan
            out[leg] = min(max(raw, 0.0), 1.0) if math.isfinite(raw) else math.nan
        return out
