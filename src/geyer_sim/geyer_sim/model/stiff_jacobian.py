"""Approximate Jacobian of the stiff force laws, for the linearly implicit (W-method) step.

The stiffness of this model is local (reference §8 item 14): the contact laws (damping
k·|Δy|/v_max ≈ 10⁴ N·s/m on a foot), the soft joint limits (the torque doubles at 1 °/s), the
pressure sheets and, in eccentric contraction, the CE velocity law. Their derivatives are
analytic and cheap:

* generalized stiffness K = ∂Q/∂q and damping D = ∂Q/∂q̇ of contact (Jₚᵀ·(∂F/∂p)·Jₚ per point in
  contact), soft limits (Gⱼᵀ·∂M/∂φ·Gⱼ with Gⱼ = ∂φⱼ/∂q) and sheets (diagonal);
* the diagonal ∂(dl_CE/dt)/∂l_CE of each CE, by a one-sided difference.

Everything else (inertial coupling, muscle moment arms, gravity) is left out: a W-method keeps
its order for any matrix, the approximation only has to carry the stiff eigenvalues.
"""

import math

from .body import P_BALL, P_HEEL, global_index
from .compiled import core_function
from .dynamics import ground_height
from .muscles import muscle_force_and_velocity
from .state import (
    IA_HAT,
    IACT,
    ID_ANGLE_RATE,
    ILCE,
    IQ,
    IQD,
    LEG_BASE,
    NQ,
    ZC_ANCHOR,
    ZC_CONTACT,
    ZC_STICK,
)


@core_function
def _add_joint_terms(K, D, gi, gj, si, sj, k_phi, d_phi):
    """Add ∂M/∂φ, ∂M/∂φ̇ of a joint φ = sᵢ·q[gi] + sⱼ·q[gj] + const to K and D."""
    idx = (gi, gj)
    sgn = (si, sj)
    for a in range(2):
        for b in range(2):
            K[idx[a], idx[b]] += sgn[a] * sgn[b] * k_phi
            D[idx[a], idx[b]] += sgn[a] * sgn[b] * d_phi


@core_function
def _limit_derivatives(phi, rate, lower, upper, c, w):
    """∂M_lim/∂φ and ∂M_lim/∂φ̇ of ``muscles.soft_limit_torque``."""
    k_phi = 0.0
    d_phi = 0.0
    if not math.isnan(upper):
        dphi = phi - upper
        if dphi > 0.0 and rate / w > -1.0:
            k_phi -= c * (1.0 + rate / w)
            d_phi -= c * dphi / w
    if not math.isnan(lower):
        dphi = phi - lower
        if dphi < 0.0 and rate / w < 1.0:
            k_phi -= c * (1.0 - rate / w)
            d_phi += c * dphi / w
    return k_phi, d_phi


@core_function
def stiff_jacobian(y, z, C, W, K, D, ce_diag):
    """Fill K, D (NQ×NQ) and ce_diag (14) at state y; W must hold ``derivatives(y)``'s kinematics."""
    K[:, :] = 0.0
    D[:, :] = 0.0
    kp = ((0.0, 0.0), (0.0, 0.0))
    for leg in range(2):
        for k in range(2):
            p = P_HEEL if k == 0 else P_BALL
            i = 2 * leg + k
            x, yy = W.pos[leg, p, 0], W.pos[leg, p, 1]
            vx, vy = W.vel[leg, p, 0], W.vel[leg, p, 1]
            pen = yy - ground_height(x, C)
            if pen > 0.0 or vy / C.vy >= 1.0:
                continue
            # vertical law F_y = −k·Δy·(1 − ẏ/v)
            fy = -C.ky * pen * (1.0 - vy / C.vy)
            kyy = -C.ky * (1.0 - vy / C.vy)
            dyy = C.ky * pen / C.vy
            kxx = kxy = dxx = dxy = 0.0
            if z[ZC_CONTACT + i] != 0.0:
                if z[ZC_STICK + i] != 0.0:
                    dx = x - z[ZC_ANCHOR + i]
                    sgn = 1.0 if dx > 0.0 else (-1.0 if dx < 0.0 else 0.0)
                    if fy > 0.0:
                        kxx = -C.kx * (1.0 + sgn * vx / C.vx)
                        dxx = -C.kx * abs(dx) / C.vx
                else:
                    s = 1.0 if vx > 0.0 else (-1.0 if vx < 0.0 else 0.0)
                    kxy = -s * C.mu_slide * kyy
                    dxy = -s * C.mu_slide * dyy
            kp = ((kxx, kxy), (0.0, kyy))
            dp = ((dxx, dxy), (0.0, dyy))
            J = W.jac[leg, p]
            for a in range(6):
                ga = global_index(leg, a)
                for b in range(6):
                    gb = global_index(leg, b)
                    sk = 0.0
                    sd = 0.0
                    for r in range(2):
                        for s2 in range(2):
                            jj = J[r, a] * J[s2, b]
                            sk += jj * kp[r][s2]
                            sd += jj * dp[r][s2]
                    K[ga, gb] += sk
                    D[ga, gb] += sd
    nan = float("nan")
    for leg in range(2):
        b = LEG_BASE[leg]
        j = 3 * leg
        # ankle φ = a_shank − a_foot; knee φ = a_shank − a_thigh + π; hip φ = a_hat − a_thigh + π
        ka, da = _limit_derivatives(W.phi[j], W.phi_rate[j], C.ankle_lo, C.ankle_hi, C.c_lim, C.w_lim)
        _add_joint_terms(K, D, b + 2, b + 3, 1.0, -1.0, ka, da)
        kk, dk = _limit_derivatives(W.phi[j + 1], W.phi_rate[j + 1], nan, C.knee_hi, C.c_lim, C.w_lim)
        _add_joint_terms(K, D, b + 2, b, 1.0, -1.0, kk, dk)
        kh, dh = _limit_derivatives(W.phi[j + 2], W.phi_rate[j + 2], nan, C.hip_hi, C.c_lim, C.w_lim)
        _add_joint_terms(K, D, IA_HAT, b, 1.0, -1.0, kh, dh)
        # pressure sheet F = −k·dx·(1 + sgn(dx)·ḋx/v)
        dxs = y[IQ + b + 1]
        rate = y[IQD + b + 1]
        sg = 1.0 if dxs > 0.0 else (-1.0 if dxs < 0.0 else 0.0)
        K[b + 1, b + 1] += -C.k_sheet * (1.0 + sg * rate / C.v_sheet)
        D[b + 1, b + 1] += -C.k_sheet * abs(dxs) / C.v_sheet
        if C.dev_on != 0.0:  # device interface τ_s = k·(θ_a − φ) + d·(θ̇_a − φ̇) on each joint
            _add_joint_terms(K, D, b + 2, b + 3, 1.0, -1.0, -C.dev_k[j], -C.dev_d[j])
            _add_joint_terms(K, D, b + 2, b, 1.0, -1.0, -C.dev_k[j + 1], -C.dev_d[j + 1])
            _add_joint_terms(K, D, IA_HAT, b, 1.0, -1.0, -C.dev_k[j + 2], -C.dev_d[j + 2])
    for i in range(14):
        m = i % 7
        l_ce = y[ILCE + i]
        step = 1e-7 * C.l_opt[m]
        _, v1 = muscle_force_and_velocity(l_ce + step, W.l_mtu[i], y[IACT + i], m, C)
        ce_diag[i] = (v1 - W.v_ce[i]) / step  # W holds derivatives(y)
    return NQ


@core_function
def device_blocks(y, C, out_ab):
    """(a, b) of the two linear pairs of each actuator (``dynamics.device_derivatives``):
    torque tracking v̇ = −ω²·τ_a − 2ζω·v + …, output θ̈_a = −k/J·θ_a − c/J·θ̇_a + … with
    c = d + b_visc + F_c·∂tanh(θ̇_a/ω_ε)/∂θ̇_a (the local slope of the smoothed friction)."""
    for j in range(6):
        w = C.dev_omega[j]
        out_ab[0, j, 0] = -w * w
        out_ab[0, j, 1] = -2.0 * C.dev_zeta[j] * w
        inv_j = 1.0 / C.dev_inertia[j]
        t = math.tanh(y[ID_ANGLE_RATE + j] / C.dev_v_eps[j]) if C.dev_v_eps[j] > 0.0 else 0.0
        slope = C.dev_fc[j] * (1.0 - t * t) / C.dev_v_eps[j] if C.dev_v_eps[j] > 0.0 else 0.0
        out_ab[1, j, 0] = -C.dev_k[j] * inv_j
        out_ab[1, j, 1] = -(C.dev_d[j] + C.dev_fv[j] + slope) * inv_j
