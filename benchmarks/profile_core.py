"""Where one step of the walking core spends its time (issue 10, item 1).

Walks the converged gait, snapshots the state every 10 ms over one stride (both single- and
double-support phases, every contact mode), then times each part of the adaptive loop on
those states, in a compiled loop of many repetitions (CPU time of this process):
derivatives (one stage), the stiff Jacobian, the 11×11 LU of the W-method matrix, one
block solve, a whole ROS2 step, the per-tick work (sensors, fall check, delay buffer and
reflexes), the contact-mode update after an accepted step, the record row and the metabolic
sample; with the default since issue 10's fifth session also the coupled W's extra terms
(tendons, contacts), the CE block's elimination and ``ros2w_foh``'s next-tick stimulation.
With the counts of ``Simulation.step_stats`` over the timed walk it prints the
budget of one simulated second: count × cost per part, against the measured total.

    nice -n 12 .venv/bin/python benchmarks/profile_core.py [--duration 20] [--set KEY=VALUE ...]

A benchmark, not a test. The first run compiles the timing loop (≈ 1 min, cached after).
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from geyer_sim.model import kernel
from geyer_sim.model.body import copy_matrix, mass_matrix_and_forces, solve_spd
from geyer_sim.model.dynamics import derivatives, muscle_state
from geyer_sim.model.integrator import (
    ROS2_GAMMA,
    _muscle_tendon_block,
    _w_solve,
    lu_factor,
    ros2w_step,
)
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation
from geyer_sim.model.state import NQ, Z_STIM
from geyer_sim.model.stiff_jacobian import (
    contact_geometry_jacobian,
    muscle_tendon_jacobian,
    stiff_jacobian,
)

PARTS = (
    "derivatives (one stage)",
    "  of which muscle state (geometry, 14 Hill muscles)",
    "  of which mass matrix, point kinematics",
    "  of which 11x11 Cholesky solve",
    "stiff Jacobian (K, D, CE diagonal)",
    "W matrix + 11x11 LU",
    "block solve (one stage)",
    "whole ROS2 step",
    "tick: sensors, fall check, delays, reflexes",
    "contact-mode update + copies",
    "record row (from the tick's derivatives)",
    "metabolic sample",
    # the default's parts since issue 10's fifth session (0 counts where not used)
    "coupled W: tendon and contact terms",
    "coupled W: CE block eliminated into the matrix",
    "ros2w_foh: the next tick's stimulation",
)


@numba.njit(cache=True, error_model="numpy")
def _time_part(part, reps, ys, zs, C, W, B, buf, delayed, assist, power, row, h):
    """Run part ``part`` ``reps`` times, cycling over the snapshot states; returns a checksum
    (so the work cannot be optimised away)."""
    ny, nz = ys.shape[1], zs.shape[1]
    met = (np.ones(14), np.full(14, 0.5), np.full(14, 0.1), np.full(14, 10.0))
    return _time_part_loop(part, reps, ys, zs, C, W, B, buf, delayed, assist, power, row, h, np.empty(ny),
                           np.empty(nz), np.empty(nz), np.empty(ny), np.empty(delayed.shape[0]),
                           np.empty((4, 14)), met)


@numba.njit(cache=True, error_model="numpy", _nrt=False)  # as the loops (kernel LOOP_NO_NRT)
def _time_part_loop(part, reps, ys, zs, C, W, B, buf, delayed, assist, power, row, h, y, z, z2, y_out,
                    sig, work14, met):
    n_states = ys.shape[0]
    ny = ys.shape[1]
    fce, fl, lnorm, energy = work14[0], work14[1], work14[2], work14[3]
    acc = 0.0
    for r in range(reps):
        s = r % n_states
        for i in range(ny):
            y[i] = ys[s, i]
        for i in range(z.shape[0]):
            z[i] = zs[s, i]
        stim = z[Z_STIM : Z_STIM + 14]
        if part == 0:
            derivatives(y, z, stim, assist, C, W, B.f)
            acc += B.f[NQ]
        elif part == 1:
            muscle_state(y, C, W)
            acc += W.force[3]
        elif part == 2:
            mass_matrix_and_forces(y[:NQ], y[NQ : 2 * NQ], C, W.pos, W.vel, W.jac, W.bias, W.coef, W.M, W.rhs)
            acc += W.M[3, 3]
        elif part == 3:
            copy_matrix(W.M_full, W.M)
            solve_spd(W.M, W.rhs, W.qdd)
            acc += W.qdd[3]
        elif part == 4:
            stiff_jacobian(y, z, C, W, B.K, B.D, B.ce_diag)
            acc += B.K[3, 3]
        elif part == 5:
            g = ROS2_GAMMA * h
            for i in range(NQ):
                for j in range(NQ):
                    B.A[i, j] = W.M_full[i, j] - g * B.D[i, j] - g * g * B.K[i, j]
            lu_factor(B.A, B.piv)
            acc += B.A[NQ - 1, NQ - 1]
        elif part == 6:
            _w_solve(B.f, h, B, C, B.k1)
            acc += B.k1[NQ]
        elif part == 7:
            acc += ros2w_step(y, z, stim, assist, h, C, W, B, y_out, 1e-3, 1e-3)
        elif part == 8:  # W is the tick-end derivatives' (kernel TICK_DERIVATIVES)
            acc += kernel.fall_cause(y, C, W)
            kernel.neural_tick(y, z, buf, delayed, 1000 + r, C, W, sig)
            acc += z[Z_STIM]
        elif part == 9:
            for i in range(z.shape[0]):  # as the loop: modes of a trial copy, then kept
                z2[i] = z[i]
            kernel.update_contacts(y, z2, C, W)
            for i in range(ny):
                y_out[i] = y[i]
            for i in range(z.shape[0]):
                z[i] = z2[i]
            acc += z[0]
        elif part == 10:  # from the tick-end derivatives' W
            kernel.write_row(y, z, assist, 0.0, power, delayed, C, W, row)
            acc += row[5]
        elif part == 11:
            kernel.accumulate_metabolic_energy(y, z, C, W, met, 1e-3, power, energy, fce, fl, lnorm)
            acc += power[0]
        elif part == 12:
            muscle_tendon_jacobian(y, C, W, B.K, B.arm_force, B.arm_length, B.k_tendon, B.dv_dl_mtu, B.kphi)
            contact_geometry_jacobian(y, z, C, W, B.K)
            acc += B.K[3, 3]
        elif part == 13:
            _muscle_tendon_block(B, ROS2_GAMMA * h)
            acc += B.A[3, 3]
        else:
            kernel.stimulation_of_next_tick(buf, 1000 + r, C, z, z2, sig, fce)
            acc += fce[0]
    return acc


def snapshots(sim: Simulation, start_s: float, span_s: float, every_s: float):
    sim.run(start_s)
    ys, zs = [], []
    for _ in range(round(span_s / every_s)):
        sim.advance(every_s)
        ys.append(sim.y.copy())
        zs.append(sim.z.copy())
    return np.array(ys), np.array(zs)


def part_costs_us(sim: Simulation, ys, zs, reps: int, h: float) -> list[float]:
    args = (ys, zs, sim.constants, sim._workspace, sim._w_buffers, sim._buffer.copy(), sim._delayed.copy(), np.zeros(12),
            np.zeros(14), np.zeros(kernel.N_COLUMNS), h)
    costs = []
    for part in range(len(PARTS)):
        _time_part(part, 10, *args)  # compile / warm
        c0 = time.process_time()
        _time_part(part, reps, *args)
        costs.append((time.process_time() - c0) / reps * 1e6)
    return costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="timed walk for the counts (s)")
    parser.add_argument("--reps", type=int, default=200_000)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="parameter override, e.g. integration.dt_s=1e-3")
    args = parser.parse_args()
    overrides = {}
    for item in args.set:
        key, value = item.split("=", 1)
        try:
            overrides[key] = float(value)
        except ValueError:
            overrides[key] = value
    params = load_parameters(overrides=overrides)

    sim = Simulation(params)
    sim.run(0.01)
    sim.reset()
    c0 = time.process_time()
    sim.run(args.duration)
    cpu = time.process_time() - c0
    acc, rej_err, rej_ev = (int(v) for v in sim.step_stats)
    dur = sim.time_s
    ticks = dur / sim.constants.dt
    print(f"{params.integrator}, {overrides or 'defaults'}: {dur:.0f} s walk, {cpu:.2f} CPU s "
          f"({dur / cpu:.1f}x real time), {cpu / dur * 1e3:.1f} ms CPU per simulated s")
    print(f"per simulated second: {acc / dur:.0f} accepted steps, {rej_err / dur:.0f} rejected by the "
          f"error test, {rej_ev / dur:.0f} rejected at a contact event; {ticks / dur:.0f} neural ticks "
          f"({acc / ticks:.2f} accepted steps per tick); mean accepted step {dur / acc * 1e6:.0f} us")

    ys, zs = snapshots(Simulation(params), 10.0, 1.2, 0.01)
    h = min(sim.constants.dt, dur / acc)
    costs = part_costs_us(sim, ys, zs, args.reps, h)
    attempts = (acc + rej_err + rej_ev) / dur
    foh = ticks / dur if params.integrator == "ros2w_foh" else 0.0
    # kernel TICK_DERIVATIVES: one derivatives at each tick's end is also the first stage of
    # its next tick's first attempt; an attempt after a rejection reuses stage 1 and the
    # Jacobian blocks. So derivatives: stage 2 of every attempt, stage 1 of the accepted steps
    # after a tick's first, and the tick ends (acc + attempts in all); Jacobian blocks: acc.
    jacobians = acc / dur
    coupled = jacobians if sim.constants.w_coupled else 0.0
    counts = [acc / dur + attempts, None, None, None, jacobians, attempts, 2 * attempts, None, ticks / dur,
              attempts, 1000.0 / 1.0, ticks / dur / sim.constants.met_every, coupled,
              attempts if sim.constants.w_coupled else 0.0, foh]
    print(f"\n{'part':44s} {'us each':>8s} {'per sim s':>10s} {'ms CPU/sim s':>13s}")
    budget = 0.0
    for name, cost, count in zip(PARTS, costs, counts, strict=True):
        if count is None:
            note = "(2 stages, Jacobian, LU, 2 solves)" if name.startswith("whole") else ""
            print(f"{name:44s} {cost:8.2f} {'':>10s} {note:>13s}")
            continue
        ms = cost * count / 1e3
        budget += ms
        print(f"{name:44s} {cost:8.2f} {count:10.0f} {ms:13.2f}")
    total = cpu / dur * 1e3
    print(f"{'sum of the parts':44s} {'':8s} {'':10s} {budget:13.2f}")
    print(f"{'measured walk':44s} {'':8s} {'':10s} {total:13.2f}  (rest: loop, step control, "
          f"copies, Python: {total - budget:.2f})")


if __name__ == "__main__":
    main()
