"""Gait events from stance flags and gait-cycle normalisation (heel strike to heel strike).

A gait cycle (stride) of a leg runs from one of its heel strikes (stance onset) to the
next; it is expressed in percent, 0 … 100 %, sampled at ``N_CYCLE_POINTS`` = 101 points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

N_CYCLE_POINTS = 101
CYCLE_PERCENT = np.linspace(0.0, 100.0, N_CYCLE_POINTS)


def stance_edges_s(time_s: np.ndarray, stance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Heel strikes (False → True) and toe-offs (True → False) of one leg's stance flag, s.

    The time of an edge is the first sample with the new value. A foot in stance at the
    first sample has no heel strike there (it was not observed).
    """
    s = np.asarray(stance, dtype=bool)
    change = np.flatnonzero(s[1:] != s[:-1]) + 1
    on = change[s[change]]
    off = change[~s[change]]
    t = np.asarray(time_s, dtype=float)
    return t[on], t[off]


@dataclass(frozen=True)
class CycleAverage:
    """A signal over the gait cycle: per-stride curves and their mean ± sd."""

    percent: np.ndarray  # (101,)
    cycles: np.ndarray  # (n_strides, 101, ...) one curve per stride
    mean: np.ndarray  # (101, ...)
    sd: np.ndarray  # (101, ...), population sd (ddof = 0); zeros with one stride

    @property
    def n_strides(self) -> int:
        return int(self.cycles.shape[0])


def stride_intervals_s(
    heel_strike_s: np.ndarray, window_s: tuple[float, float] | None = None
) -> np.ndarray:
    """(k, 2) [start, end] of the complete strides, optionally only those inside a window."""
    hs = np.asarray(heel_strike_s, dtype=float)
    if len(hs) < 2:
        return np.empty((0, 2))
    pairs = np.stack([hs[:-1], hs[1:]], axis=1)
    if window_s is not None:
        lo, hi = window_s
        pairs = pairs[(pairs[:, 0] >= lo - 1e-12) & (pairs[:, 1] <= hi + 1e-12)]
    return pairs


def normalise_to_cycle(
    time_s: np.ndarray,
    signal: np.ndarray,
    heel_strike_s: np.ndarray,
    *,
    window_s: tuple[float, float] | None = None,
    n_points: int = N_CYCLE_POINTS,
) -> CycleAverage:
    """Resample ``signal`` (n,) or (n, k) per stride to ``n_points`` and average the strides.

    Each stride [hs_i, hs_{i+1}] is mapped linearly onto 0 … 100 % and the signal is
    linearly interpolated there. Strides outside ``window_s`` are left out. With no
    complete stride, ``cycles`` is empty and ``mean``/``sd`` are NaN.
    """
    t = np.asarray(time_s, dtype=float)
    x = np.asarray(signal, dtype=float)
    flat = x.reshape(len(t), -1)
    fraction = np.linspace(0.0, 1.0, n_points)
    strides = stride_intervals_s(heel_strike_s, window_s)
    curves = np.empty((len(strides), n_points, flat.shape[1]))
    for i, (start, end) in enumerate(strides):
        at = start + fraction * (end - start)
        # the stride's samples and one on either side: np.interp gives the same values as
        # over the whole walk, without copying the whole walk for every stride
        lo = max(int(np.searchsorted(t, start, side="left")) - 1, 0)
        hi = min(int(np.searchsorted(t, end, side="right")) + 1, len(t))
        part = flat[lo:hi]
        for j in range(flat.shape[1]):
            curves[i, :, j] = np.interp(at, t[lo:hi], part[:, j])
    shape = x.shape[1:]
    cycles = curves.reshape((len(strides), n_points, *shape))
    if len(strides):
        mean = cycles.mean(axis=0)
        sd = cycles.std(axis=0)
    else:
        mean = np.full((n_points, *shape), np.nan)
        sd = np.full((n_points, *shape), np.nan)
    return CycleAverage(np.linspace(0.0, 100.0, n_points), cycles, mean, sd)
