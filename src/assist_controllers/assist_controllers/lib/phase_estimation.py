"""Gait phase estimators: time since heel strike over the mean stride, or the thigh's phase portrait.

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

:class:`PhasePortraitEstimator` needs no events: the polar angle of the normalised thigh
angle–velocity portrait (Quintero, Villarreal & Gregg 2016/2018). Both give ``update(sensors)
-> (2,) phase`` and ``rate_per_s() -> (2,)``; ``phase_estimator`` parameters choose one
(``PHASE_ESTIMATORS``).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from geyer_sim.model.sensors import JOINT_NAMES, WalkerSensors

from .params import ParamSpec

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

    def rate_per_s(self) -> np.ndarray:
        """(2,) phase rate (strides per second): 1 / mean stride, NaN while unknown."""
        return 1.0 / self._mean_stride_s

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


def thigh_angle_rad(sensors: WalkerSensors) -> tuple[np.ndarray, np.ndarray]:
    """(2,) sagittal thigh angle from the vertical (forward positive, rad) and its rate (rad/s):
    θ_thigh = θ_hip − trunk_pitch (hip angle between trunk and thigh, as the shank velocity above),
    what a thigh-mounted IMU measures."""
    a = np.asarray(sensors.joint_angle_rad, dtype=float)[_HIP] - float(sensors.trunk_pitch_rad)
    v = np.asarray(sensors.joint_velocity_rad_s, dtype=float)[_HIP] - float(sensors.trunk_pitch_rate_rad_s)
    return a, v


class _SlidingExtremum:
    """Maximum of the samples of the last ``window_s`` (monotonic deque, O(1) amortised)."""

    def __init__(self, window_s: float) -> None:
        self.window_s = window_s
        self._q: deque[tuple[float, float]] = deque()

    def push(self, time_s: float, value: float) -> float:
        q = self._q
        while q and q[-1][1] <= value:
            q.pop()
        q.append((time_s, value))
        while q[0][0] < time_s - self.window_s:
            q.popleft()
        return q[0][1]


class PhasePortraitEstimator:
    """Per-leg gait phase from the phase portrait of the thigh angle.

    Quintero, Villarreal & Gregg (2016, IEEE IROS; Quintero et al. 2018, IEEE TRO 34:686-701):
    the thigh angle θ and its velocity θ̇, each centred and scaled to the unit interval, trace a
    near-circle once per stride; its polar angle is a phase variable that needs no event
    detection and follows speed changes within the stride:

        x = (θ − c_θ)/a_θ,   y = (θ̇ − c_θ̇)/a_θ̇,   ψ = atan2(−y, x),
        phase = (ψ/2π − phase_offset) mod 1

    with c = (max + min)/2 and a = (max − min)/2 of the last ``window_s`` of samples (the
    online normalisation and centring; Quintero et al. take them per stride). ψ = 0 is the
    thigh's maximal flexion (late swing) and grows through stance (θ̇ < 0) and swing;
    ``phase_offset`` puts phase 0 at heel strike (its default is measured on the walker). The
    phase is NaN until one window has been seen, and where the ranges are under
    ``min_range`` (standing still). It is not linear in time: the portrait is not a circle; and
    near maximal thigh flexion the terminal-swing retraction loops back over ψ = 0, so the
    phase can step back across 0/1 for ≈ 0.1-0.3 s around heel strike (on the walker; the
    torque profiles are zero there).
    The phase rate (for reference velocities) is 1 / the mean of the last ``n_cycles`` cycle
    durations (phase wraps), NaN before the first full cycle.
    """

    def __init__(
        self,
        window_s: float = 2.0,
        phase_offset: float = 0.0,
        n_cycles: int = 3,
        min_range_rad: float = 0.05,
        min_cycle_s: float = 0.4,
        max_cycle_s: float = 3.0,
    ) -> None:
        if window_s <= 0 or n_cycles < 1 or min_range_rad <= 0:
            raise ValueError("need window_s > 0, n_cycles >= 1 and min_range_rad > 0")
        self.window_s = float(window_s)
        self.phase_offset = float(phase_offset)
        self.n_cycles = int(n_cycles)
        self.min_range_rad = float(min_range_rad)
        self.min_cycle_s = float(min_cycle_s)
        self.max_cycle_s = float(max_cycle_s)
        self.reset()

    def reset(self) -> None:
        # per leg: max θ, max −θ, max θ̇, max −θ̇ over the window
        self._extrema = [[_SlidingExtremum(self.window_s) for _ in range(4)] for _ in range(2)]
        self._start_s: float | None = None
        self._previous = [math.nan, math.nan]
        self._last_wrap_s = [math.nan, math.nan]
        self._cycles: list[deque[float]] = [deque(maxlen=self.n_cycles) for _ in range(2)]
        self.raw_phase = np.full(2, math.nan)  # ψ/2π without the offset (for calibration)

    def rate_per_s(self) -> np.ndarray:
        """(2,) phase rate (strides per second), NaN before a full cycle."""
        return np.array([1.0 / (sum(c) / len(c)) if c else math.nan for c in self._cycles])

    def update(self, sensors: WalkerSensors) -> np.ndarray:
        """(2,) phase fraction of each leg's stride in [0, 1); NaN while unknown."""
        t = float(sensors.time_s)
        if self._start_s is None:
            self._start_s = t
        angle, rate = thigh_angle_rad(sensors)
        out = np.full(2, math.nan)
        filled = t - self._start_s >= self.window_s
        for leg in range(2):
            a, v = float(angle[leg]), float(rate[leg])
            if not (math.isfinite(a) and math.isfinite(v)):
                continue
            ext = self._extrema[leg]
            hi_a, lo_a = ext[0].push(t, a), -ext[1].push(t, -a)
            hi_v, lo_v = ext[2].push(t, v), -ext[3].push(t, -v)
            half_a, half_v = 0.5 * (hi_a - lo_a), 0.5 * (hi_v - lo_v)
            if not filled or half_a < 0.5 * self.min_range_rad or half_v <= 0.0:
                continue
            x = (a - 0.5 * (hi_a + lo_a)) / half_a
            y = (v - 0.5 * (hi_v + lo_v)) / half_v
            raw = (math.atan2(-y, x) / (2.0 * math.pi)) % 1.0
            self.raw_phase[leg] = raw
            phase = (raw - self.phase_offset) % 1.0
            previous = self._previous[leg]
            last = self._last_wrap_s[leg]
            # one cycle completed; wraps within min_cycle_s of the last are the terminal-swing
            # retraction looping back over ψ = 0 (phase steps back and forth), not new cycles
            if previous > 0.75 and phase < 0.25 and not t - last < self.min_cycle_s:
                if t - last <= self.max_cycle_s:
                    self._cycles[leg].append(t - last)
                self._last_wrap_s[leg] = t
            self._previous[leg] = phase
            out[leg] = phase
        return out


#: phase estimators selectable by the phase-based controllers (parameter ``phase_estimator``)
PHASE_ESTIMATORS = ("heel_strike", "phase_portrait")

#: ψ/2π of the thigh phase portrait at heel strike on the walker: circular mean over the heel
#: strikes of 5-30 s of the unassisted default walk (left 0.0496, right 0.0499, spread < 0.01;
#: with the default integrator before issue 10's coupled W: 0.0475 and 0.0476)
WALKER_PORTRAIT_OFFSET = 0.0496


def make_phase_estimator(
    kind: str,
    n_strides: int = 3,
    heel_strike_detector: str = "sim",
    portrait_window_s: float = 2.0,
    portrait_phase_offset: float = WALKER_PORTRAIT_OFFSET,
) -> StridePhaseEstimator | PhasePortraitEstimator:
    """The estimator named ``kind`` (one of ``PHASE_ESTIMATORS``) with its settings."""
    if kind == "heel_strike":
        return StridePhaseEstimator(n_strides=n_strides, detector=HEEL_STRIKE_DETECTORS[heel_strike_detector]())
    if kind == "phase_portrait":
        return PhasePortraitEstimator(window_s=portrait_window_s, phase_offset=portrait_phase_offset,
                                      n_cycles=n_strides)
    raise ValueError(f"phase estimator {kind!r}: expected one of {PHASE_ESTIMATORS}")


def phase_params() -> tuple[ParamSpec, ...]:
    """The ``ParamSpec`` entries that choose and set the phase estimator of a controller."""
    return (
        ParamSpec(
            "phase_estimator", "heel_strike", None, None, "",
            "heel_strike: time since heel strike / mean stride; phase_portrait: polar angle of "
            "the normalised thigh angle-velocity portrait (no events)",
            "own choice: heel strikes as Jackson & Collins 2015 / Zhang et al. 2017 by default; "
            "the portrait after Quintero, Villarreal & Gregg 2016/2018",
            choices=PHASE_ESTIMATORS,
        ),
        ParamSpec(
            "portrait_window_s", 2.0, 0.5, 10.0, "s",
            "phase_portrait: window of the online centring/scaling (max and min of θ, θ̇)",
            "own choice: ≥ 1.5 strides of the walker (1.18 s), so a full cycle is always in it",
        ),
        ParamSpec(
            "portrait_phase_offset", WALKER_PORTRAIT_OFFSET, 0.0, 1.0, "stride",
            "phase_portrait: ψ/2π at heel strike, subtracted so that phase 0 is heel strike",
            "measured: circular mean at the heel strikes of 5-30 s of the unassisted walker "
            "(tests/test_controllers_impedance.py checks it)",
        ),
    )
