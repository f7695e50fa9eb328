"""Four-parameter torque profile of Zhang et al. (2017).

Zhang, Fiers, Witte, Jackson, Poggensee, Atkeson & Collins (2017) "Human-in-the-loop
optimization of exoskeleton assistance during walking", Science 356:1280-1284: the
ankle torque over a stride is parameterised by peak torque, peak time, rise time and
fall time (times in % of stride from heel strike); onset = peak − rise,
offset = peak + fall. Between the nodes (onset, 0), (peak, peak torque), (offset, 0)
the shape is piecewise cubic with zero slope at every node, i.e. a cubic Hermite
("smoothstep") rise and fall, and zero outside [onset, offset].

Differences from the device, on purpose: the emulator kept a small pre-tension
(≈ 2 N·m) before onset to keep its Bowden cable taut; a simulated actuator needs
none, so this profile is exactly zero there. A public implementation (P. Pridham
2023, citing Zhang 2017) ends its falling cubic with a non-zero slope at offset; we
could not check the paper's supplement and use zero slope (C¹ everywhere).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_SCALAR_PATH_MAX = 4  # up to this many phases, a Python loop is ≈ 10× faster than ufuncs


def _smoothstep(s: np.ndarray | float) -> np.ndarray | float:
    """Cubic Hermite 0 → 1 on s ∈ [0, 1] with zero end slopes: 3s² − 2s³."""
    return s * s * (3.0 - 2.0 * s)


@dataclass(frozen=True)
class TorqueProfile:
    """Zhang et al. (2017) profile; torque in N·m (sign applied by the caller)."""

    peak_torque_nm: float
    peak_time_fraction: float
    rise_time_fraction: float
    fall_time_fraction: float

    def __post_init__(self) -> None:
        if self.rise_time_fraction <= 0.0 or self.fall_time_fraction <= 0.0:
            raise ValueError("rise_time_fraction and fall_time_fraction must be > 0")
        if self.onset_fraction < 0.0 or self.offset_fraction > 1.0:
            raise ValueError(
                "profile must fit in one stride: peak_time_fraction − rise_time_fraction = "
                f"{self.onset_fraction:.3f} must be in [0, 1] and peak_time_fraction + "
                f"fall_time_fraction = {self.offset_fraction:.3f} must be in [0, 1]"
            )

    @property
    def onset_fraction(self) -> float:
        return self.peak_time_fraction - self.rise_time_fraction

    @property
    def offset_fraction(self) -> float:
        return self.peak_time_fraction + self.fall_time_fraction

    def torque(self, phase_fraction: float | np.ndarray) -> np.ndarray:
        """Torque at stride phase(s) in [0, 1]; NaN phase gives 0 (phase unknown)."""
        x = np.asarray(phase_fraction, dtype=float)
        if x.ndim == 1 and x.size <= _SCALAR_PATH_MAX:  # a controller's per-leg call: no ufuncs
            return np.array([self.peak_torque_nm * self._shape(float(v)) for v in x])
        rise = (x - self.onset_fraction) / self.rise_time_fraction
        fall = (x - self.peak_time_fraction) / self.fall_time_fraction
        shape = np.where(
            (rise >= 0.0) & (x <= self.peak_time_fraction),
            _smoothstep(np.clip(rise, 0.0, 1.0)),
            np.where((fall > 0.0) & (fall <= 1.0), 1.0 - _smoothstep(np.clip(fall, 0.0, 1.0)), 0.0),
        )
        return self.peak_torque_nm * np.nan_to_num(shape, nan=0.0)

    def _shape(self, x: float) -> float:
        """The profile's shape (0..1) at one phase; the same arithmetic as the array path."""
        if math.isnan(x):  # phase unknown
            return 0.0
        rise = (x - self.onset_fraction) / self.rise_time_fraction
        if rise >= 0.0 and x <= self.peak_time_fraction:
            return _smoothstep(min(max(rise, 0.0), 1.0))
        fall = (x - self.peak_time_fraction) / self.fall_time_fraction
        if 0.0 < fall <= 1.0:
            return 1.0 - _smoothstep(fall)
        return 0.0
