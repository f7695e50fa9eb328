"""Figures of the analysis report (PNG), each with an optional baseline overlay.

Gait-cycle figures show mean ± sd over the steady strides of each leg (left blue solid,
right red dashed; heel strike → heel strike of the same leg, steady window as in
:func:`geyer_sim.analysis.gait.summarise`); a baseline walk is drawn as grey dashed means
(both legs, no band). Clinical convention: angle, torque and power positive in flexion /
dorsiflexion; joint power = torque × angular velocity (power the muscles or the device
deliver to the joint).

* ``joint_angles.png`` — hip, knee, ankle angle;
* ``joint_torques.png`` — muscle (+ soft-limit) joint torque without assistance, N·m/kg;
* ``joint_powers.png`` — muscle joint power, W/kg, with positive / negative work per stride;
* ``grf.png`` — vertical and horizontal GRF, body weights (30 Hz low-pass);
* ``muscle_activation.png`` — activation of the 7 muscles per leg;
* ``assistance.png`` — assistance torque and its mechanical power per assisted joint, with
  positive / negative work per stride (only if some joint was assisted);
* ``metabolic.png`` — metabolic cost per muscle (both legs, contribution to the cost of
  transport, J/(kg·m)) and the total cost of transport.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from .gait import LEG_NAMES, _trapezoid, lowpass, sample_rate_hz, time_span
from .gait_cycle import stride_intervals_s
from .gait_data import GaitData
from .plots import (
    DPI,
    JOINT_LABELS,
    MUSCLE_LONG_NAMES,
    MUSCLES_PER_LEG,
    _band,
    _Cycles,
    _headroom,
    _toe_off_lines,
)

BASELINE_STYLE = {"color": "0.45", "ls": (0, (4, 2)), "lw": 1.3}
CYCLE_XLABEL = "gait cycle (% of stride, heel strike → heel strike); dotted: toe-off"
JOINT_TYPES = ("hip", "knee", "ankle")


def _strides(n: int) -> str:
    return f"{n} stride" if n == 1 else f"{n} strides"


def _baseline(
    ax: Any, cycles: _Cycles | None, signal_of_leg: Any, scale: float = 1.0, suffix: str = ""
) -> None:
    """Grey dashed baseline means of both legs (label once)."""
    if cycles is None:
        return
    n = cycles.n_strides(0) + cycles.n_strides(1)
    for leg in range(2):
        avg = cycles.average(leg, signal_of_leg(cycles.data, leg))
        ax.plot(avg.percent, avg.mean * scale, **BASELINE_STYLE,
                label=f"baseline (left, right; {_strides(n)}){suffix}" if leg == 0 else None)


def _labels(cycles: _Cycles) -> dict[str, str]:
    return {name: f"{name} (mean ± sd, {_strides(cycles.n_strides(leg))})" for leg, name in enumerate(LEG_NAMES)}


def _finish(fig: Any, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def work_per_stride_j(cycles: _Cycles, leg: int, power_w: np.ndarray) -> tuple[float, float]:
    """Mean positive and negative work (J) per steady stride of ``leg`` of a power signal."""
    t = cycles.data.time_s
    pos, neg = [], []
    for start, end in stride_intervals_s(cycles.heel_strikes[leg], cycles.window):
        inside = time_span(t, start, end, include_end=True)
        pos.append(_trapezoid(np.maximum(power_w[inside], 0.0), t[inside]))
        neg.append(_trapezoid(np.minimum(power_w[inside], 0.0), t[inside]))
    if not pos:
        return float("nan"), float("nan")
    return float(np.mean(pos)), float(np.mean(neg))


def _joint_cycle_figure(
    data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path, title: str,
    signal: Any, unit: str, scale: float, work: bool = False,
) -> Path:
    """3 rows (hip, knee, ankle) of ``signal(data, joint_index)`` over the gait cycle."""
    labels = _labels(cycles)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 9.0), sharex=True, constrained_layout=True)
    for row, (joint, ylabel) in enumerate(JOINT_LABELS):
        ax = axes[row]
        for leg, name in enumerate(LEG_NAMES):
            j = 3 * leg + row
            label = labels[name]
            if work:
                pos, neg = work_per_stride_j(cycles, leg, signal(data, j) * data.body_mass_kg)
                label = f"{name}: work/stride +{pos:.1f} / {neg:.1f} J"
            _band(ax, cycles.average(leg, signal(data, j)), name, label, scale=scale)
        suffix = ""
        if work and base is not None:
            w = [work_per_stride_j(base, leg, signal(base.data, 3 * leg + row) * base.data.body_mass_kg)
                 for leg in range(2)]
            suffix = ": work/stride " + ", ".join(f"+{p:.1f} / {n:.1f} J" for p, n in w)
        _baseline(ax, base, lambda d, leg, row=row: signal(d, 3 * leg + row), scale, suffix)
        _toe_off_lines(ax, cycles)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(f"{joint} power (+ = generation)\n({unit})" if work else f"{ylabel}\n({unit})")
        ax.set_title(joint.capitalize(), loc="left", fontsize=10)
        ax.grid(alpha=0.3)
        _headroom(ax, 0.45 if work or base is not None else 0.3)
        ax.legend(fontsize=7.5, loc="upper center", ncol=2 if not work else 1)
    axes[-1].set_xlabel(CYCLE_XLABEL)
    axes[-1].set_xlim(0, 100)
    fig.suptitle(title)
    return _finish(fig, path)


def plot_joint_angles(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    return _joint_cycle_figure(
        data, cycles, base, path, "Joint angles over the gait cycle (clinical convention)",
        lambda d, j: d.joint_angle_rad[:, j], "deg", 180.0 / np.pi,
    )


def plot_joint_torques(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    return _joint_cycle_figure(
        data, cycles, base, path,
        "Muscle joint torque (muscles + soft limits, without assistance), per body mass\n"
        "positive = flexion / dorsiflexion torque",
        lambda d, j: d.joint_muscle_torque_nm[:, j] / d.body_mass_kg, "N·m/kg", 1.0,
    )


def plot_joint_powers(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    return _joint_cycle_figure(
        data, cycles, base, path,
        "Muscle joint power (muscle torque × angular velocity), per body mass\n"
        "positive = muscles generate energy; work per stride in the legend",
        lambda d, j: d.joint_muscle_torque_nm[:, j] * d.joint_velocity_rad_s[:, j] / d.body_mass_kg,
        "W/kg", 1.0, work=True,
    )


def plot_grf(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    """Vertical and horizontal GRF (body weights) over the gait cycle."""
    labels = _labels(cycles)

    def grf_bw(d: GaitData) -> np.ndarray:
        return lowpass(d.grf_n, sample_rate_hz(d.time_s)) / d.body_weight_n

    g = grf_bw(data)
    g_base = grf_bw(base.data) if base is not None else None
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 7.0), sharex=True, constrained_layout=True)
    for row, (comp, label) in enumerate(((1, "vertical GRF (up +)"), (0, "horizontal GRF (forward +)"))):
        ax = axes[row]
        for leg, name in enumerate(LEG_NAMES):
            _band(ax, cycles.average(leg, g[:, leg, comp]), name, labels[name])
        if base is not None:
            _baseline(ax, base, lambda d, leg, comp=comp: g_base[:, leg, comp])
        _toe_off_lines(ax, cycles)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(f"{label}\n(body weights, BW = {data.body_weight_n:.0f} N)")
        ax.grid(alpha=0.3)
        _headroom(ax, 0.35)
        ax.legend(fontsize=7.5, loc="upper center", ncol=2)
    axes[-1].set_xlabel(CYCLE_XLABEL)
    axes[-1].set_xlim(0, 100)
    fig.suptitle("Ground reaction force on the foot over the gait cycle (low-passed at 30 Hz)")
    return _finish(fig, path)


def plot_muscle_activation(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    """Activation of the 7 muscles per leg over the gait cycle."""
    labels = _labels(cycles)
    fig, axes = plt.subplots(4, 2, figsize=(11.0, 10.0), sharex=True, constrained_layout=True)
    flat = axes.ravel()
    for m, muscle in enumerate(MUSCLES_PER_LEG):
        ax = flat[m]
        for leg, name in enumerate(LEG_NAMES):
            _band(ax, cycles.average(leg, data.activation[:, 7 * leg + m]), name, labels[name])
        if base is not None and base.data.activation is not None:
            _baseline(ax, base, lambda d, leg, m=m: d.activation[:, 7 * leg + m])
        _toe_off_lines(ax, cycles)
        ax.set_title(f"{muscle} ({MUSCLE_LONG_NAMES[muscle]})", loc="left", fontsize=10)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel("activation (0–1)")
        ax.grid(alpha=0.3)
    handles, texts = flat[0].get_legend_handles_labels()
    flat[-1].axis("off")
    flat[-1].legend(handles, texts, loc="center", fontsize=9)
    for ax in (axes[-1, 0], axes[-2, 1]):
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel("gait cycle (% of stride); dotted: toe-off")
    axes[0, 0].set_xlim(0, 100)
    fig.suptitle("Muscle activation over the gait cycle (each leg by its own heel strikes)")
    return _finish(fig, path)


def assisted_joint_types(*datas: GaitData) -> list[int]:
    """Rows (0 hip, 1 knee, 2 ankle) with nonzero assistance on either leg in any data."""
    rows = set()
    for d in datas:
        if d is None or d.assist_torque_nm is None:
            continue
        used = np.any(np.abs(d.assist_torque_nm) > 1e-9, axis=0)
        rows |= {j % 3 for j in np.flatnonzero(used)}
    return sorted(rows)


def plot_assistance(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path | None:
    """Assistance torque and mechanical power (τ·ω) per assisted joint; None if unassisted."""
    rows = assisted_joint_types(data, base.data if base is not None else None)
    if not rows:
        return None
    labels = _labels(cycles)
    fig, axes = plt.subplots(len(rows), 2, figsize=(12.0, 3.6 * len(rows) + 0.8),
                             sharex=True, constrained_layout=True, squeeze=False)
    for r, row in enumerate(rows):
        joint = JOINT_TYPES[row]
        ax_t, ax_p = axes[r]
        for leg, name in enumerate(LEG_NAMES):
            j = 3 * leg + row
            tau = data.assist_torque_nm[:, j]
            power = tau * data.joint_velocity_rad_s[:, j]
            _band(ax_t, cycles.average(leg, tau), name, labels[name])
            pos, neg = work_per_stride_j(cycles, leg, power)
            _band(ax_p, cycles.average(leg, power), name, f"{name}: work/stride +{pos:.2f} / {neg:.2f} J")
        if base is not None and base.data.assist_torque_nm is not None:
            _baseline(ax_t, base, lambda d, leg, row=row: d.assist_torque_nm[:, 3 * leg + row])
            _baseline(ax_p, base, lambda d, leg, row=row: d.assist_torque_nm[:, 3 * leg + row]
                      * d.joint_velocity_rad_s[:, 3 * leg + row])
        for ax in (ax_t, ax_p):
            _toe_off_lines(ax, cycles)
            ax.axhline(0.0, color="0.6", lw=0.6)
            ax.grid(alpha=0.3)
            _headroom(ax, 0.4)
            ax.legend(fontsize=7.5, loc="upper center", ncol=1)
        sign = "dorsiflexion (+) / plantarflexion (−)" if joint == "ankle" else "flexion (+) / extension (−)"
        ax_t.set_ylabel(f"{joint} assistance torque\n{sign} (N·m)")
        ax_p.set_ylabel(f"{joint} assistance power τ·ω\n(W; + = device does work on the body)")
        ax_t.set_title(f"{joint.capitalize()}: torque", loc="left", fontsize=10)
        ax_p.set_title(f"{joint.capitalize()}: mechanical power", loc="left", fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel(CYCLE_XLABEL)
        ax.set_xlim(0, 100)
    fig.suptitle("Assistance torque applied to the walker and its mechanical power over the gait cycle")
    return _finish(fig, path)


def metabolic_cost_per_muscle(data: GaitData, window: tuple[float, float]) -> dict[str, Any]:
    """Per muscle (both legs summed): energy in the window (J) and J/(kg·m); CoT."""
    t = data.time_s
    inside = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    dx = float(data.hip_x_m[inside][-1] - data.hip_x_m[inside][0]) if inside.any() else float("nan")
    energy = np.array([_trapezoid(data.metabolic_power_w[inside, i], t[inside]) for i in range(14)])
    per_muscle = energy[:7] + energy[7:]
    norm = data.body_mass_kg * dx if dx > 0 else float("nan")
    return {
        "window_s": window, "distance_m": dx,
        "energy_j": dict(zip(MUSCLES_PER_LEG, per_muscle.tolist(), strict=True)),
        "energy_per_leg_j": {"left": energy[:7].tolist(), "right": energy[7:].tolist()},
        "cost_j_per_kg_m": dict(zip(MUSCLES_PER_LEG, (per_muscle / norm).tolist(), strict=True)),
        "cot_j_per_kg_m": float(per_muscle.sum() / norm),
    }


def plot_metabolic(data: GaitData, cycles: _Cycles, base: _Cycles | None, path: Path) -> Path:
    """Bar charts: per-muscle contribution to the cost of transport, and the total."""
    cost = metabolic_cost_per_muscle(data, cycles.window)
    base_cost = metabolic_cost_per_muscle(base.data, base.window) if base is not None else None
    fig, (ax, ax_tot) = plt.subplots(1, 2, figsize=(12.0, 4.8), constrained_layout=True,
                                     gridspec_kw={"width_ratios": [4, 1]})
    x = np.arange(len(MUSCLES_PER_LEG))
    width = 0.4 if base_cost else 0.6
    values = np.array([cost["cost_j_per_kg_m"][m] for m in MUSCLES_PER_LEG])
    offset = width / 2 if base_cost else 0.0
    bars = ax.bar(x + offset, values, width, color="tab:green", label="this walk")
    if base_cost:
        bvals = np.array([base_cost["cost_j_per_kg_m"][m] for m in MUSCLES_PER_LEG])
        ax.bar(x - offset, bvals, width, color="0.7", edgecolor="0.4", hatch="//", label="baseline")
        for bar, v, b in zip(bars, values, bvals, strict=True):
            if b > 0:
                ax.annotate(f"{100 * (v - b) / b:+.0f} %", (bar.get_x() + bar.get_width() / 2, max(v, b)),
                            ha="center", va="bottom", fontsize=8, xytext=(-width * 20, 2),
                            textcoords="offset points")
    ax.set_xticks(x, [f"{m}\n{MUSCLE_LONG_NAMES[m]}" for m in MUSCLES_PER_LEG], fontsize=8)
    ax.set_ylabel("metabolic cost per muscle (both legs)\nJ per kg body mass per m travelled")
    ax.set_title("Per muscle (sum = cost of transport)", loc="left", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    _headroom(ax, 0.15)
    ax.legend(fontsize=8)
    names, totals, colors = ["this walk"], [cost["cot_j_per_kg_m"]], ["tab:green"]
    if base_cost:
        names.insert(0, "baseline")
        totals.insert(0, base_cost["cot_j_per_kg_m"])
        colors.insert(0, "0.7")
    tb = ax_tot.bar(names, totals, color=colors, edgecolor="0.4")
    for bar, v in zip(tb, totals, strict=True):
        ax_tot.annotate(f"{v:.2f}", (bar.get_x() + bar.get_width() / 2, v), ha="center", va="bottom", fontsize=9)
    if base_cost and base_cost["cot_j_per_kg_m"] > 0:
        change = 100 * (cost["cot_j_per_kg_m"] - base_cost["cot_j_per_kg_m"]) / base_cost["cot_j_per_kg_m"]
        ax_tot.set_title(f"Cost of transport\n{change:+.1f} % vs baseline", fontsize=10)
    else:
        ax_tot.set_title("Cost of transport", fontsize=10)
    ax_tot.set_ylabel("J/(kg·m), muscles only (no basal)")
    _headroom(ax_tot, 0.15)
    ax_tot.grid(axis="y", alpha=0.3)
    w = cycles.window
    fig.suptitle(f"Metabolic cost (Umberger muscle model), steady window {w[0]:.1f}–{w[1]:.1f} s")
    return _finish(fig, path)


def make_report_plots(data: GaitData, directory: Path, baseline: GaitData | None = None) -> list[Path]:
    """Write every figure the data allow into ``directory``; returns the PNG paths."""
    directory.mkdir(parents=True, exist_ok=True)
    cycles = _Cycles(data)
    base = _Cycles(baseline) if baseline is not None else None
    paths = [
        plot_joint_angles(data, cycles, base, directory / "joint_angles.png"),
        plot_grf(data, cycles, base, directory / "grf.png"),
    ]
    if data.joint_muscle_torque_nm is not None:
        with_base = base if base is not None and base.data.joint_muscle_torque_nm is not None else None
        paths.append(plot_joint_torques(data, cycles, with_base, directory / "joint_torques.png"))
        if data.joint_velocity_rad_s is not None:
            paths.append(plot_joint_powers(data, cycles, with_base, directory / "joint_powers.png"))
    if data.activation is not None:
        paths.append(plot_muscle_activation(data, cycles, base, directory / "muscle_activation.png"))
    if data.joint_velocity_rad_s is not None:
        path = plot_assistance(data, cycles, base, directory / "assistance.png")
        if path is not None:
            paths.append(path)
    if data.metabolic_power_w is not None:
        with_base = base if base is not None and base.data.metabolic_power_w is not None else None
        paths.append(plot_metabolic(data, cycles, with_base, directory / "metabolic.png"))
    return paths
