"""Chapter 3 of the thesis, derived with sympy: field orientation (eqs 3.3–3.8), the
omega_e >= 0 torque bound and the input-power bound, the regulator's load (Appendix 4), the
synchronous current regulator (eqs 3.9–3.15) and its pole placement (eqs 3.16–3.24).

Each function raises ``AssertionError`` when a derivation no longer holds, or when the
package (``hbrake.model.control``) no longer equals it, and returns what the book prints. The errata
page's sections of the same equations (:func:`current_regulator_section`,
:func:`pole_placement_section`) record them in the errata ledger
(:mod:`hbrake.chapters.derivations_ledger`) and leave the package checks to the functions here.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np
import pandas as pd
import sympy as sp
from scipy.optimize import brentq

from hbrake.chapters.derivations_ledger import Ledger, Section, glue_value, say
from hbrake.display import Number as N
from hbrake.model.control import (
    CurrentRegulatorGains,
    break_even_speed,
    i_ds_command,
    i_qs_command,
    power_coefficients,
    power_torque_limit,
    regenerative_torque_limit,
    regulator_voltages,
)
from hbrake.model.machine import frame_change
from hbrake.scenarios import entries

P, Lm, Lr, Ls, Rr = sp.symbols("P L_m L_r L_s R_r", positive=True)
iqs, ids, iqr, idr, lqr, Te, wr, we = sp.symbols(
    "i_qs i_ds i_qr i_dr lambda_qr T_e omega_r omega_e", real=True
)
ldr = sp.symbols("lambda_dr", positive=True)
# regulator symbols (Laplace domain)
s, Kr, taur, LTs = sp.symbols("s K_r tau_r L_T", positive=True)
Iq, Istar, E, Id, Idstar, Ed = sp.symbols("i_qs i_qs^* e_qT i_ds i_ds^* e_dT", real=True)
Lr_ = sp.symbols("L_r", positive=True)


def field_orientation(p50) -> None:
    """Eqs 3.4, 3.7, 3.8, the FOC torque, the slip frequency and the omega_e >= 0 torque bound
    from A4.5–A4.6, eq. 2.32 and the rotor voltage equations; ``hbrake.model.control``'s
    ``i_qs_command``, ``i_ds_command`` and ``regenerative_torque_limit`` are these.

    Parameters
    ----------
    p50 : hbrake.model.machine.InductionMachineParameters
        The main motor (Table II), for the numerical comparison.
    """
    rot = sp.solve([sp.Eq(lqr, Lr * iqr + Lm * iqs), sp.Eq(ldr, Lr * idr + Lm * ids)], [iqr, idr], dict=True)[
        0
    ]
    assert sp.simplify(rot[iqr] - (lqr - Lm * iqs) / Lr) == 0  # A4.10
    assert sp.simplify(rot[idr] - (ldr - Lm * ids) / Lr) == 0  # A4.11
    k = sp.Rational(3, 2) * P / 2
    Te_flux = sp.simplify((k * Lm * (iqs * idr - ids * iqr)).subs(rot))  # eq. 2.32
    assert sp.simplify(Te_flux - k * Lm / Lr * (ldr * iqs - lqr * ids)) == 0
    Te_foc = Te_flux.subs(lqr, 0)  # eq. 3.3
    assert sp.simplify(Te_foc - k * Lm / Lr * ldr * iqs) == 0
    iqs_cmd = sp.solve(sp.Eq(Te, Te_foc), iqs)[0]
    assert sp.simplify(iqs_cmd - sp.Rational(4, 3) / P * Lr / Lm * Te / ldr) == 0  # eq. 3.7
    # rotor voltage equations 2.28-2.29 (v_r = 0), lambda_qr = 0, p lambda = 0
    rq = Rr * iqr + (we - wr) * ldr
    rd = Rr * idr
    assert sp.solve(rd, idr) == [0]  # eq. 3.4 follows
    ids_cmd = sp.solve(sp.Eq(ldr, (Lr * idr + Lm * ids).subs(idr, 0)), ids)[0]
    assert sp.simplify(ids_cmd - ldr / Lm) == 0  # eq. 3.8
    iqr_foc = rot[iqr].subs(lqr, 0)
    w_slip = sp.solve(rq.subs(iqr, iqr_foc), we)[0] - wr
    assert sp.simplify(w_slip - Rr * Lm / Lr * iqs / ldr) == 0  # slip frequency
    iqs_edge = sp.solve(sp.Eq(w_slip, -wr), iqs)[0]
    T_edge = sp.simplify(Te_foc.subs(iqs, iqs_edge))
    assert sp.simplify(T_edge + k * ldr**2 * wr / Rr) == 0  # no-plugging bound
    w_slip_T = sp.simplify(w_slip.subs(iqs, iqs_cmd))
    assert sp.simplify(w_slip_T - 4 * Rr * Te / (3 * P * ldr**2)) == 0
    wrp = sp.Symbol("omega_r", positive=True)
    T_bound = k * ldr**2 * wrp / Rr
    sol = sp.solve_univariate_inequality((wr + w_slip_T).subs(wr, wrp) >= 0, Te, relational=True)
    assert sp.simplify(sol.lhs + T_bound) == 0 and sol.rhs == Te and isinstance(sol, sp.LessThan)
    assert sp.simplify(sp.nsimplify(regenerative_torque_limit(ldr, wrp, P, Rr)) - T_bound) == 0
    f_bound = sp.lambdify((ldr, wrp, P, Rr), T_bound)
    for lam, w_r in ((0.954, 60.4), (0.7, 5.0), (1.1, 300.0)):
        assert math.isclose(
            regenerative_torque_limit(lam, w_r, 4, 0.228), f_bound(lam, w_r, 4, 0.228), rel_tol=1e-14
        )
    assert regenerative_torque_limit(0.954, -3.0, 4, 0.228) == 0.0
    # rotor copper loss under FOC = T_e (omega_e - omega_r) / (P/2)
    assert sp.simplify(sp.Rational(3, 2) * Rr * iqr_foc**2 - Te_foc * w_slip / (P / 2)) == 0
    f37 = sp.lambdify((Te, ldr, P, Lr, Lm), iqs_cmd)
    for T_star, lam in ((-400.0, 0.95), (123.4, 0.7)):
        assert math.isclose(
            i_qs_command(T_star, lam, p50.P, p50.L_r, p50.L_m),
            f37(T_star, lam, p50.P, p50.L_r, p50.L_m),
            rel_tol=1e-13,
        )
    assert math.isclose(i_ds_command(0.95, p50.L_m), 0.95 / p50.L_m, rel_tol=1e-15)


def transient_inductance_table(machines: dict):
    """A4.22 from A4.18 and the error of A4.23 (exactly l_lr^2 / L_r), checked symbolically
    and against the package's ``L_T`` and ``L_T_approx``.

    Parameters
    ----------
    machines : dict
        Glue key (``"main"``, ``"aux"``) to machine parameters.

    Returns
    -------
    rows : list of tuple
        Per machine: name, L_T exact and approximate (mH), error (%), L_r (mH), L_r / L_T.
    values : dict
        Glue values ``LT_<key>_mH``, ``LTa_<key>_mH``, ``LT_<key>_err_pct``, ``Lr_over_LT_<key>``.
    """
    lls, llr = sp.symbols("l_ls l_lr", positive=True)
    LT = (Ls * Lr - Lm**2) / Lr  # A4.18
    LT_a422 = ((Lm + lls) * (Lm + llr) - Lm**2) / (Lm + llr)
    assert sp.simplify(LT.subs({Ls: Lm + lls, Lr: Lm + llr}) - LT_a422) == 0  # A4.22
    err = sp.simplify((lls + llr) - LT_a422)  # A4.23 - exact
    assert sp.simplify(err - llr**2 / (Lm + llr)) == 0
    rows, values = [], {}
    for key, p in machines.items():
        assert math.isclose(p.L_T, (p.L_s * p.L_r - p.L_m**2) / p.L_r, rel_tol=1e-14)
        assert math.isclose(p.L_T_approx - p.L_T, p.L_lr**2 / p.L_r, rel_tol=1e-9)
        rel = p.L_T_approx / p.L_T - 1.0
        values.update(
            {
                f"LT_{key}_mH": 1e3 * p.L_T,
                f"LTa_{key}_mH": 1e3 * p.L_T_approx,
                f"LT_{key}_err_pct": 100.0 * rel,
                f"Lr_over_LT_{key}": p.L_r / p.L_T,
            }
        )
        rows.append(
            (
                p.name,
                f"{N(1e3 * p.L_T):.4f}",
                f"{N(1e3 * p.L_T_approx):.4f}",
                f"{N(100 * rel):+.2f}",
                f"{N(1e3 * p.L_r):.3f}",
                f"{N(p.L_r / p.L_T):.2f}",
            )
        )
    return rows, values


PI = Kr * (1 + 1 / (taur * s))
CHAR = s**2 + Kr / LTs * s + Kr / (LTs * taur)
"""The characteristic polynomial of the derived eq. 3.14."""


@cache
def current_regulator() -> dict:
    """The q loop of eq. 3.14 derived from A4.19 and the derived eq. 3.9; the residues the
    printed decouplings (3.9, 3.10, 3.12) leave; the package's ``regulator_voltages``.

    Returns
    -------
    dict
        ``num`` (numerator of the closed q loop, collected), ``den`` (monic denominator),
        ``res_printed`` (omega_e (L_T + L_r) i_ds), ``res_312`` (2 omega_e L_T i_ds),
        ``res_d`` (omega_e (L_r - L_T) i_qs): sympy expressions in the module's symbols.
    """
    plant_q = we * LTs * Id + LTs * s * Iq + E  # A4.19, Laplace
    ctrl_q = PI * (Istar - Iq) + we * LTs * Id  # eq. 3.9, derived
    ctrl_q_printed = PI * (Istar - Iq) - Id * Lr_ * we  # eq. 3.9, printed
    ctrl_q_312 = PI * (Istar - Iq) - Id * LTs * we  # right side of eq. 3.12
    I_cl = sp.solve(sp.Eq(plant_q, ctrl_q), Iq)[0]
    eq314_ref = Kr * (taur * s + 1) * Istar / (LTs * taur * CHAR)
    eq314_dist = E * taur * s / (LTs * taur * CHAR)
    assert sp.simplify(I_cl - (eq314_ref - eq314_dist)) == 0  # derived eq. 3.14
    assert sp.simplify(I_cl - (eq314_ref + eq314_dist)) != 0  # printed sign of e_qT
    assert sp.simplify(sp.diff(I_cl, Id)) == 0  # no i_ds in the q loop
    den = sp.Poly(sp.fraction(sp.together(I_cl))[1], s).monic()
    assert den == sp.Poly(CHAR, s)
    assert sp.limit(I_cl.subs(Istar, 1), s, 0) == 1  # zero steady-state error
    res_printed = sp.simplify(ctrl_q - ctrl_q_printed)
    res_312 = sp.simplify(ctrl_q - ctrl_q_312)
    assert sp.simplify(res_printed - we * (LTs + Lr_) * Id) == 0 and res_printed != 0
    assert sp.simplify(res_312 - 2 * we * LTs * Id) == 0 and res_312 != 0
    plant_d = -we * LTs * Iq + LTs * s * Id + Ed
    ctrl_d = PI * (Idstar - Id) - we * LTs * Iq
    ctrl_d_printed = PI * (Idstar - Id) - Iq * Lr_ * we
    Id_cl = sp.solve(sp.Eq(plant_d, ctrl_d), Id)[0]
    assert sp.simplify(sp.diff(Id_cl, Iq)) == 0
    res_d = sp.simplify(ctrl_d - ctrl_d_printed)
    assert sp.simplify(res_d - we * (Lr_ - LTs) * Iq) == 0 and res_d != 0
    assert sp.simplify(s**2 + Kr / Lr_ * s + Kr / (Lr_ * taur) - CHAR) != 0  # printed 3.15
    eq_, ed_, xq, xd = sp.symbols("e_q e_d x_q x_d", real=True)
    g_sym = CurrentRegulatorGains(K_r=Kr, tau_r=taur, s_1=sp.Symbol("s_1"))
    vq_pkg, vd_pkg = regulator_voltages(g_sym, LTs, eq_, ed_, xq, xd, Iq, Id, we)
    assert sp.simplify(vq_pkg - (Kr * eq_ + Kr / taur * xq + we * LTs * Id)) == 0
    assert sp.simplify(vd_pkg - (Kr * ed_ + Kr / taur * xd - we * LTs * Iq)) == 0
    num = sp.collect(sp.expand(sp.simplify(I_cl * LTs * taur * CHAR)), [Istar, E])
    return {"num": num, "den": den.as_expr(), "res_printed": res_printed, "res_312": res_312, "res_d": res_d}


def residues(p, omega_e, i_qs, i_ds) -> tuple[float, float]:
    """Largest residues (V) of the printed decouplings 3.9 (q) and 3.10 (d) along a run.

    Parameters
    ----------
    p : hbrake.model.machine.InductionMachineParameters
    omega_e, i_qs, i_ds : numpy.ndarray
        Frame speed (rad/s) and stator currents (A) along the run.
    """
    r = current_regulator()
    f_q = sp.lambdify((we, Id), r["res_printed"].subs({LTs: p.L_T, Lr_: p.L_r}))
    f_d = sp.lambdify((we, Iq), r["res_d"].subs({LTs: p.L_T, Lr_: p.L_r}))
    return float(np.max(np.abs(f_q(omega_e, i_ds)))), float(np.max(np.abs(f_d(omega_e, i_qs))))


def pole_placement(p, f_1: float) -> dict:
    """Eqs 3.16–3.24 derived (matching coefficients with (s + s1)(s + s2)); the package's
    ``CurrentRegulatorGains.from_pole_placement`` checked against them at ``f_1``.

    Returns
    -------
    dict
        Glue values ``f_1``, ``s_1``, ``K_r``, ``tau_r_us``, the poles with r_s kept
        (``poles_rs_fast``/``_slow``, in units of s_1), the gain designed with the printed L_r
        and its poles (``K_Lr``, ``pole_Lr_fast``/``_slow``), ``w_1_f1``; and ``poles``
        (the closed-loop poles, rad/s, not glued).
    """
    s1, s2, f1 = sp.symbols("s_1 s_2 f_1", positive=True)
    target = sp.Poly(sp.expand((s + s1) * (s + s2)), s)
    ours_poly = sp.Poly(CHAR, s)
    gains = sp.solve(
        [sp.Eq(a, b) for a, b in zip(ours_poly.all_coeffs()[1:], target.all_coeffs()[1:], strict=True)],
        [Kr, taur],
        dict=True,
    )
    assert len(gains) == 1
    gains = gains[0]
    assert sp.simplify(gains[Kr] - LTs * (s1 + s2)) == 0  # eq. 3.18 (L_T)
    assert sp.simplify(gains[taur] - (1 / s1 + 1 / s2)) == 0  # eq. 3.19
    assert sp.simplify(gains[Kr] - Lr_ * (s1 + s2)) != 0  # printed 3.18 (L_r)
    assert sp.simplify(sum(sp.solve(CHAR, s)) + Kr / LTs) == 0
    K323 = sp.simplify(gains[Kr].subs(s2, s1))
    tau324 = sp.simplify(gains[taur].subs(s2, s1))
    assert sp.simplify(K323 - 2 * LTs * s1) == 0 and sp.simplify(tau324 - 2 / s1) == 0
    assert sp.simplify((2 * sp.pi * f1) / 10 - sp.pi * f1 / 5) == 0  # eq. 3.22
    wn = sp.sqrt((Kr / (LTs * taur)).subs({Kr: K323, taur: tau324}))
    zeta = sp.simplify((Kr / LTs).subs({Kr: K323}) / (2 * wn))
    assert sp.simplify(wn - s1) == 0 and zeta == 1  # eqs 3.20-3.21
    g = CurrentRegulatorGains.from_pole_placement(p.L_T, f_1)
    s1_num = float((sp.pi * f1 / 5).subs(f1, f_1))
    assert math.isclose(g.s_1, s1_num, rel_tol=1e-14)
    assert math.isclose(g.K_r, float(K323.subs({LTs: p.L_T, s1: s1_num})), rel_tol=1e-14)
    assert math.isclose(g.tau_r, float(tau324.subs(s1, s1_num)), rel_tol=1e-14)
    poles = np.roots([1.0, g.K_r / p.L_T, g.K_r / (p.L_T * g.tau_r)])
    assert np.allclose(poles, -g.s_1, rtol=1e-6)
    poles_rs = np.roots([1.0, (g.K_r + p.R_s) / p.L_T, g.K_r / (p.L_T * g.tau_r)])
    K_Lr = 2.0 * p.L_r * g.s_1
    poles_Lr = np.sort(np.roots([1.0, K_Lr / p.L_T, K_Lr / (p.L_T * g.tau_r)]).real)
    return {
        "f_1": f_1,
        "s_1": g.s_1,
        "K_r": g.K_r,
        "tau_r_us": 1e6 * g.tau_r,
        "poles_rs_fast": -poles_rs.real.min() / g.s_1,
        "poles_rs_slow": -poles_rs.real.max() / g.s_1,
        "K_Lr": K_Lr,
        "pole_Lr_fast": -poles_Lr[0] / g.s_1,
        "pole_Lr_slow": -poles_Lr[1] / g.s_1,
        "w_1_f1": 2 * math.pi * f_1,
        "poles": poles,
    }


# --- the errata page's sections (hbrake.chapters.derivations_ledger) ---------------------------------


def current_loop_matrix(m, f1: float, we: float, printed: bool) -> np.ndarray:
    """The linear current loop at the frame speed ``we``: plant A4.19–A4.20 with ``L_T``, the
    PI of eqs 3.9–3.10 designed by pole placement at ``f1``, and the printed (``L_r``) or the
    derived (``L_T``) decoupling.

    Parameters
    ----------
    m : hbrake.model.machine.InductionMachineParameters
    f1 : float
        Switching frequency (Hz) of the pole placement (eq. 3.22).
    we : float
        Frame speed (rad/s).
    printed : bool
        The printed decoupling (``-omega_e L_r`` on both axes) instead of the derived one.

    Returns
    -------
    numpy.ndarray
        4 × 4 state matrix, states ``(i_q, i_d, x_q, x_d)`` (``x``: integral of the error),
        at ``i* = 0``, ``e = 0``.
    """
    gk = CurrentRegulatorGains.from_pole_placement(m.L_T, f1)
    K, tau, LT, Lr = gk.K_r, gk.tau_r, m.L_T, m.L_r
    cq = -we * Lr if printed else we * LT
    cd = -we * Lr if printed else -we * LT
    return np.array(
        [
            [-K / LT, (cq - we * LT) / LT, K / tau / LT, 0.0],
            [(cd + we * LT) / LT, -K / LT, 0.0, K / tau / LT],
            [-1.0, 0.0, 0.0, 0.0],
            [0.0, -1.0, 0.0, 0.0],
        ]
    )


def current_regulator_section(L: Ledger, ns: dict[str, Any]) -> Section:  # noqa: C901
    """The errata page's §3.3: the current regulator's decoupling (eqs 3.9–3.10) derived in the
    page's symbols, and the current loop's poles with the printed and the derived decoupling;
    the package's ``regulator_voltages`` is checked by :func:`current_regulator`.

    Parameters
    ----------
    L : hbrake.chapters.derivations_ledger.Ledger
        Records the checks and errata.
    ns : dict
        Names of the earlier sections (:attr:`hbrake.chapters.derivations_ledger.Section.names`).

    Returns
    -------
    hbrake.chapters.derivations_ledger.Section
    """
    values: dict[str, Any] = {}
    text: list[str] = []
    w_e = ns["w_e"]
    i_ds = ns["i_ds"]
    i_qs = ns["i_qs"]
    L_r = ns["L_r"]
    p50 = ns["p50"]
    s_, K_r, tau_r, L_T, e_qT, e_dT, iq_st, id_st = sp.symbols(
        "s K_r tau_r L_T e_qT e_dT i_qs_star i_ds_star"
    )
    PI = K_r * (1 + 1 / (tau_r * s_))
    c_q, c_d = sp.symbols("c_q c_d")
    loop_q = (w_e * L_T * i_ds + s_ * L_T * i_qs + e_qT) - ((iq_st - i_qs) * PI + c_q * i_ds)  # A4.19 = v_qs*
    loop_d = (-w_e * L_T * i_qs + s_ * L_T * i_ds + e_dT) - (
        (id_st - i_ds) * PI + c_d * i_qs
    )  # A4.20 = v_ds*
    cq_sol = sp.solve(sp.diff(loop_q, i_ds), c_q)[0]
    cd_sol = sp.solve(sp.diff(loop_d, i_qs), c_d)[0]
    assert cq_sol == w_e * L_T and cd_sol == -w_e * L_T
    v_q_print = (iq_st - i_qs) * PI - i_ds * L_r * w_e
    v_d_print = (id_st - i_ds) * PI - i_qs * L_r * w_e
    v_q_der = (iq_st - i_qs) * PI + cq_sol * i_ds
    v_d_der = (id_st - i_ds) * PI + cd_sol * i_qs
    # hbrake: control.regulator_voltages is the derived form in the time domain (checked there)
    current_regulator()

    f1 = entries("regen")["foc.f_1"].value
    s1 = CurrentRegulatorGains.from_pole_placement(p50.L_T, f1).s_1
    ev_p = np.linalg.eigvals(current_loop_matrix(p50, f1, p50.omega_b, True))
    ev_d = np.linalg.eigvals(current_loop_matrix(p50, f1, p50.omega_b, False))
    assert np.allclose(ev_d, -s1, rtol=1e-5)  # derived: 4 poles at -s_1
    cplx = ev_p[np.abs(ev_p.imag) > 1.0]
    zeta_p = float(-cplx[0].real / abs(cplx[0]))
    f_crit = brentq(
        lambda f: np.linalg.eigvals(current_loop_matrix(p50, f, p50.omega_b, True)).real.max(),
        500.0,
        f1,
        xtol=1e-6,
    )
    assert max(np.linalg.eigvals(current_loop_matrix(p50, 0.9 * f_crit, p50.omega_b, True)).real) > 0
    lam_star = entries("regen")["foc.flux_pu"].value * p50.L_m / p50.L_s * p50.V_phase_peak / p50.omega_b
    ids_star = i_ds_command(lam_star, p50.L_m)
    V_res_q = p50.omega_b * (p50.L_T + p50.L_r) * ids_star
    L.erratum(
        "3.9",
        "sign",
        v_q_print,
        v_q_der,
        f"(with 3.10) the current loop is not decoupled: at ω_e = ω_b and "
        f"f_1 = {N(f1 / 1e3):.0f} kHz the poles move from a "
        f"critically damped −{N(s1):.0f} (×4) to a pair with ζ = {N(zeta_p):.2f}, "
        f"and the loop is unstable for f_1 < "
        f"{N(f_crit / 1e3):.2f} kHz; the uncompensated q voltage ω_e (L_T + L_r) i_ds* = {N(V_res_q):.0f} V",
        "yes",
        "control.regulator_voltages",
    )
    L.erratum(
        "3.10",
        "symbol",
        v_d_print,
        v_d_der,
        "as eq. 3.9 (L_r instead of L_T on the d axis)",
        "yes",
        "control.regulator_voltages",
    )
    pd_ev = pd.DataFrame(
        {
            "decoupling": ["printed 3.9–3.10"] * 4 + ["derived"] * 4,
            "pole (rad/s)": [
                f"{N(z.real):.0f} {'+' if z.imag >= 0 else '-'} {N(abs(z.imag)):.0f}j"
                for z in sorted(ev_p, key=lambda z: (z.real, z.imag))
            ]
            + [f"{N(-s1):.0f}"] * 4,
        }
    )
    say(text, pd_ev.to_string(index=False))
    say(
        text,
        f"printed decoupling: unstable for f_1 < {N(f_crit):.0f} Hz at "
        f"omega_e = omega_b; uncompensated q voltage {N(V_res_q):.1f} V "
        f"(rated phase peak {N(p50.V_phase_peak):.1f} V)",
    )
    glue_value(values, "err_loop_order", current_loop_matrix(p50, f1, p50.omega_b, False).shape[0])
    glue_value(values, "err_f1_kHz", f1 / 1e3)
    glue_value(values, "err_s1", s1)
    glue_value(values, "err_zeta_p", zeta_p)
    glue_value(values, "err_fcrit_kHz", f_crit / 1e3)
    glue_value(values, "err_Vres_q", V_res_q)
    glue_value(values, "err_Vph", p50.V_phase_peak)
    glue_value(values, "err_ids_star", ids_star)
    names = {k: v for k, v in locals().items() if k not in ("L", "ns", "values", "text")}
    return Section(names, values, text)


def printed_318_poles(
    ns: dict[str, Any], char_der: Any, s1_: Any, L_ratio: float, s1: float
) -> tuple[list[float], float]:
    """The current loop's poles with the gains of the printed eq. 3.18 on the real plant.

    The printed eq. 3.18 designs ``K_r = 2 L_r s_1 = 2 rho L_T s_1`` (``rho = L_r/L_T``) with
    ``tau_r = 2/s_1``; on the plant ``L_T`` the characteristic polynomial (the derived eq.
    3.15) becomes ``s^2 + 2 rho s_1 s + rho s_1^2``.

    Parameters
    ----------
    ns : dict
        The page's names (``K_r``, ``tau_r``, ``L_T``, ``s_``).
    char_der : sympy.Expr
        The derived characteristic polynomial in ``s_``.
    s1_ : sympy.Symbol
        The design pole ``s_1``.
    L_ratio : float
        ``L_r/L_T`` of the machine.
    s1 : float
        The design pole (rad/s).

    Returns
    -------
    poles : list of float
        The two real poles (rad/s), sorted.
    zeta : float
        Their damping ratio, ``sqrt(rho)``.
    """
    K_r, tau_r, L_T, s_ = (ns[k] for k in ("K_r", "tau_r", "L_T", "s_"))
    rho_ = sp.Symbol("rho", positive=True)
    poles_318 = sp.solve(sp.Eq(s_**2 + (2 * rho_ * s1_) * s_ + rho_ * s1_**2, 0), s_)
    assert (
        sp.simplify(
            char_der.subs({K_r: 2 * (rho_ * L_T) * s1_, tau_r: 2 / s1_})
            - (s_**2 + 2 * rho_ * s1_ * s_ + rho_ * s1_**2)
        )
        == 0
    )
    return sorted(float(x.subs({rho_: L_ratio, s1_: s1})) for x in poles_318), math.sqrt(L_ratio)


def check_pole_choice(L: Ledger, L_T: Any, s1_: Any, s2_: Any, Kr_der: Any, tau_der: Any) -> None:
    """Record eqs 3.22–3.24: the pole at a tenth of the switching frequency, ``zeta = 1`` for a
    double pole and the gains it gives (the derived eqs 3.18–3.19 at ``s_1 = s_2``).

    Parameters
    ----------
    L : hbrake.chapters.derivations_ledger.Ledger
    L_T : sympy.Symbol
    s1_, s2_ : sympy.Symbol
        The poles.
    Kr_der, tau_der : sympy.Expr
        The derived eqs 3.18 and 3.19.
    """
    f1_, w1_ = sp.symbols("f_1 omega_1", positive=True)
    zeta, w_n = sp.symbols("zeta omega_n", positive=True)
    L.checked(
        "3.22",
        "ω_1/10 = π f_1/5 with ω_1 = 2π f_1 (f_1 in Hz, s_1 in rad/s)",
        (w1_ / 10).subs(w1_, 2 * sp.pi * f1_),
        sp.pi * f1_ / 5,
        "ch3b",
    )
    L.checked(
        "3.22 (ζ)",
        "s_1 = s_2 ⇒ ζ = 1 in eq. 3.21 (derived)",
        sp.solve(sp.Eq(2 * zeta * w_n, 2 * s1_).subs(w_n, s1_), zeta)[0],
        1,
        "ch3b",
    )
    L.checked("3.23", "eq. 3.18 (derived) at s_1 = s_2", 2 * L_T * s1_, Kr_der.subs(s2_, s1_), "ch3b")
    L.checked("3.24", "eq. 3.19 at s_1 = s_2", 2 / s1_, tau_der.subs(s2_, s1_), "ch3b")


def pole_placement_section(L: Ledger, ns: dict[str, Any]) -> Section:  # noqa: C901
    """The errata page's §3.3: the characteristic equation and pole placement (eqs 3.15–3.24)
    in the page's symbols, and the consequences of the printed eq. 3.18; the package's gains
    are checked by :func:`pole_placement`.

    Parameters
    ----------
    L : hbrake.chapters.derivations_ledger.Ledger
        Records the checks and errata.
    ns : dict
        Names of the earlier sections (:attr:`hbrake.chapters.derivations_ledger.Section.names`).

    Returns
    -------
    hbrake.chapters.derivations_ledger.Section
    """
    values: dict[str, Any] = {}
    text: list[str] = []
    iqs_314_d = ns["iqs_314_d"]
    L_T = ns["L_T"]
    tau_r = ns["tau_r"]
    s_ = ns["s_"]
    K_r = ns["K_r"]
    L_r = ns["L_r"]
    p50 = ns["p50"]
    s1 = ns["s1"]
    f1 = ns["f1"]
    s1_, s2_ = sp.symbols("s_1 s_2", positive=True)
    char_der = sp.expand(sp.denom(sp.together(iqs_314_d)) / (L_T * tau_r))
    char_der = sp.collect(sp.expand(sp.simplify(char_der)), s_)
    char_p = s_**2 + K_r / L_r * s_ + K_r / (L_r * tau_r)
    assert sp.simplify(char_der - (s_**2 + K_r / L_T * s_ + K_r / (L_T * tau_r))) == 0
    coef = sp.Poly(char_der, s_).all_coeffs()  # [1, K_r/L_T, K_r/(L_T tau_r)]
    vieta = sp.Poly(sp.expand((s_ + s1_) * (s_ + s2_)), s_).all_coeffs()  # roots -s1, -s2
    L.checked(
        "3.16 sign convention",
        "roots of eq. 3.15 are −s_1, −s_2 when s_1 + s_2 and s_1 s_2 are the coefficients",
        sp.Matrix(vieta),
        sp.Matrix([1, s1_ + s2_, s1_ * s2_]),
        "ch3b",
    )
    L_ratio = p50.L_r / p50.L_T
    L.erratum(
        "3.15",
        "symbol",
        char_p,
        char_der,
        f"the analysed loop's coefficients are off by L_r/L_T = {N(L_ratio):.1f} "
        f"(50 hp): the predicted poles are wrong",
        "yes",
        "control.CurrentRegulatorGains.from_pole_placement(L_T, f_1) designs with L_T",
    )
    L.erratum(
        "3.16",
        "symbol",
        K_r / L_r,
        coef[1],
        "as eq. 3.15",
        "yes",
        "control.CurrentRegulatorGains.from_pole_placement",
    )
    L.erratum(
        "3.17",
        "symbol",
        K_r / (L_r * tau_r),
        coef[2],
        "as eq. 3.15",
        "yes",
        "control.CurrentRegulatorGains.from_pole_placement",
    )
    Kr_der = sp.solve(sp.Eq(s1_ + s2_, coef[1]), K_r)[0]
    tau_der = sp.solve(sp.Eq(s1_ * s2_, coef[2].subs(K_r, Kr_der)), tau_r)[0]
    L.checked("3.19", "eq. 3.17 (derived) with K_r of eq. 3.18 (derived)", 1 / s1_ + 1 / s2_, tau_der, "ch3b")
    pl, zeta_318 = printed_318_poles(ns, char_der, s1_, L_ratio, s1)
    L.erratum(
        "3.18",
        "symbol",
        L_r * (s1_ + s2_),
        Kr_der,
        f"K_r {N(L_ratio):.1f}× too large (and at odds with eq. 3.23, which "
        f"has L_T): on the real plant the double pole −{N(s1):.0f} "
        f"splits into {N(pl[0]):.0f} and {N(pl[1]):.0f} rad/s (ζ = {N(zeta_318):.2f})",
        "yes",
        "control.CurrentRegulatorGains.from_pole_placement: K_r = 2 L_T s_1",
    )
    L.erratum(
        "3.21",
        "symbol",
        sp.Matrix([K_r / L_r, K_r / (L_r * tau_r)]),
        sp.Matrix([coef[1], coef[2]]),
        "as eq. 3.15",
        "yes",
        "control.CurrentRegulatorGains.from_pole_placement",
    )
    check_pole_choice(L, L_T, s1_, s2_, Kr_der, tau_der)  # eqs 3.22-3.24
    pole_placement(p50, f1)  # the package's gains are eqs 3.22-3.24 (raises if not)
    text.append(L.checked_table("ch3b"))
    glue_value(values, "err_L_ratio", L_ratio)
    glue_value(values, "err_zeta_318", zeta_318)
    glue_value(values, "err_pole_fast", -pl[0])
    glue_value(values, "err_pole_slow", -pl[1])
    say(
        text,
        f"L_r/L_T = {N(L_ratio):.2f}; printed 3.18 on the real plant: poles "
        f"{N(pl[0]):.0f} and {N(pl[1]):.0f} rad/s, zeta = {N(zeta_318):.2f}",
    )
    names = {k: v for k, v in locals().items() if k not in ("L", "ns", "values", "text")}
    return Section(names, values, text)


def phase_swap() -> dict:
    """Plugging as a swap of supply phases b and c, from the transform of eqs 2.21–2.24.

    A balanced set of phase angle ``theta`` is ``(V, 0)`` in the frame at ``theta``. After
    swapping b and c it is ``(V, 0)`` in the frame at ``-theta``, which turns the other way
    (``omega_e -> -omega_e``); the machine's own (abc) quantities do not jump, so its dq states
    enter the new frame through ``K_s(-theta) K_s(theta)^-1``: a rotation by ``-2 theta``. It
    is the identity only at ``theta = 0`` (mod pi): the continuous reversal.

    Returns
    -------
    dict
        ``before``, ``after``: the supply in the frames at ``theta`` and ``-theta`` (sympy
        column vectors, simplified); ``jump``: the 2 × 2 state map (sympy); ``identity_at``:
        the angles in [0, 2 pi) where the map is the identity.

    Raises
    ------
    AssertionError
        If the derivation does not give ``(V, 0)`` in both frames, the jump is not the
        rotation by ``-2 theta``, or :func:`hbrake.model.machine.frame_change` differs from it.
    """
    th, V = sp.symbols("theta V", real=True)
    a = 2 * sp.pi / 3

    def K(x):
        return sp.Rational(2, 3) * sp.Matrix(
            [
                [sp.cos(x), sp.cos(x - a), sp.cos(x + a)],
                [sp.sin(x), sp.sin(x - a), sp.sin(x + a)],
                [sp.Rational(1, 2)] * 3,
            ]
        )

    abc = V * sp.Matrix([sp.cos(th), sp.cos(th - a), sp.cos(th + a)])
    swapped = sp.Matrix([abc[0], abc[2], abc[1]])
    before = sp.simplify(K(th) * abc)
    after = sp.simplify(K(-th) * swapped)
    jump = (K(-th) * K(th).inv())[:2, :2]
    rotation = sp.Matrix([[sp.cos(2 * th), sp.sin(2 * th)], [-sp.sin(2 * th), sp.cos(2 * th)]])
    assert before == sp.Matrix([V, 0, 0]) and after == sp.Matrix([V, 0, 0])
    assert sp.simplify(sp.expand_trig(jump - rotation)) == sp.zeros(2, 2)
    jump = rotation  # the same matrix, in its simplest form
    for x in (0.3, 1.1, 2.0):
        assert np.allclose(np.array(jump.subs(th, x), dtype=float), frame_change(x, -x), atol=1e-12)
    identity_at = sorted(sp.solveset(sp.Eq(sp.cos(2 * th), 1), th, sp.Interval.Ropen(0, 2 * sp.pi)))
    return {"before": before, "after": after, "jump": jump, "identity_at": identity_at}


def power_bound(p50, lambda_dr: float) -> dict:
    """The input-power bound on the braking torque (``foc.regen_bound = power``), derived.

    Steady state under rotor-flux orientation (eqs 3.3, 3.4, 3.7, 3.8): ``i_ds = lambda_dr/L_m``,
    ``i_qs`` from eq. 3.7, ``i_qr = −L_m/L_r i_qs``, ``i_dr = 0``. The electrical input power is
    the mechanical power plus the stator and rotor copper losses (no magnetic energy changes),
    ``P_in = omega_m T_e + 3/2 R_s (i_qs² + i_ds²) + 3/2 R_r i_qr²``: a quadratic
    ``a T_e² + omega_m T_e + c``. ``P_in ≤ 0`` holds between its roots; the largest braking
    torque that keeps it is the root of larger magnitude, and the roots meet at the
    break-even speed ``2 sqrt(a c)``, below which no torque does. Also shown: ``P_in`` equals
    the air-gap power ``T_e omega_e/(P/2)`` plus the stator loss, so ``P_in ≤ 0`` while braking
    needs ``omega_e > 0``: the power bound lies inside the omega_e ≥ 0 bound.

    Parameters
    ----------
    p50 : hbrake.model.machine.InductionMachineParameters
        The main motor (Table II).
    lambda_dr : float
        Rotor flux (V s) of the numerical values.

    Returns
    -------
    dict
        ``P_in`` (sympy, in T_e, omega_m), ``a``, ``c`` (sympy coefficients), ``bound`` (sympy,
        the braking torque magnitude), ``w_be`` (sympy break-even speed), and the numbers
        ``a_num``, ``c_num`` (W), ``w_be_num`` (rad/s), ``T_be_num`` (N m, the bound at
        break-even), ``w_400`` (rad/s: below it ``T_max`` = 400 N m draws power).

    Raises
    ------
    AssertionError
        If a step fails or ``hbrake.model.control``'s ``power_torque_limit``,
        ``break_even_speed`` or ``power_coefficients`` differ from the derivation.
    """
    Rs, wm = sp.symbols("R_s omega_m", positive=True)
    pp = P / 2
    iqs_T = sp.Rational(4, 3) / P * Lr / Lm * Te / ldr  # eq. 3.7
    ids_T = ldr / Lm  # eq. 3.8
    iqr_T = -Lm / Lr * iqs_T  # lambda_qr = 0, A4.10
    p_cu = sp.Rational(3, 2) * (Rs * (iqs_T**2 + ids_T**2) + Rr * iqr_T**2)
    P_in = sp.expand(wm * Te + p_cu)
    poly = sp.Poly(P_in, Te)
    assert poly.degree() == 2
    a, b, c = poly.all_coeffs()
    assert sp.simplify(b - wm) == 0
    assert sp.simplify(a - 8 * (Rs * Lr**2 / Lm**2 + Rr) / (3 * P**2 * ldr**2)) == 0
    assert sp.simplify(c - sp.Rational(3, 2) * Rs * ldr**2 / Lm**2) == 0
    # the air-gap form: omega_e = omega_r + slip, slip = 4 R_r T_e / (3 P lambda_dr^2)
    w_e = pp * wm + 4 * Rr * Te / (3 * P * ldr**2)
    airgap = Te * w_e / pp + sp.Rational(3, 2) * Rs * (iqs_T**2 + ids_T**2)
    assert sp.simplify(airgap - P_in) == 0
    roots = sp.solve(sp.Eq(P_in, 0), Te)
    assert len(roots) == 2
    D = wm**2 - 4 * a * c
    bound = (wm + sp.sqrt(D)) / (2 * a)  # the braking torque magnitude of the larger root
    assert any(sp.simplify(r + bound) == 0 for r in roots)
    w_be = 2 * sp.sqrt(a * c)
    assert sp.simplify(D.subs(wm, w_be)) == 0
    # P_in <= 0 exactly between the roots: numerically, on a torque grid at two speeds
    sub = {P: p50.P, Lr: p50.L_r, Lm: p50.L_m, Rr: p50.R_r, Rs: p50.R_s, ldr: lambda_dr}
    f_P = sp.lambdify((Te, wm), P_in.subs(sub))
    f_bound = sp.lambdify(wm, bound.subs(sub))
    a_num, c_num = float(a.subs(sub)), float(c.subs(sub))
    w_be_num = float(w_be.subs(sub))
    for w in (150.0, 60.0, 1.01 * w_be_num):
        lo = -float(f_bound(w))
        hi = -(w - math.sqrt(w * w - 4 * a_num * c_num)) / (2 * a_num)
        T = np.linspace(1.5 * lo, 0.0, 2001)
        inside = (T >= lo) & (T <= hi)
        assert np.all(f_P(T[inside], w) <= 1e-9 * abs(lo * w)) and np.all(f_P(T[~inside], w) > 0.0)
        assert np.all(f_P(np.linspace(-700.0, 0.0, 701), 0.99 * w_be_num) > 0.0)  # below: none
    # the package
    pa, pc = power_coefficients(lambda_dr, p50.P, p50.R_s, p50.R_r, p50.L_r, p50.L_m)
    assert math.isclose(pa, a_num, rel_tol=1e-13) and math.isclose(pc, c_num, rel_tol=1e-13)
    w_pkg = break_even_speed(lambda_dr, p50.P, p50.R_s, p50.R_r, p50.L_r, p50.L_m)
    assert math.isclose(w_pkg, w_be_num, rel_tol=1e-13)
    for w in (150.0, 90.0, 40.0, 1.0001 * w_be_num):
        T_pkg = power_torque_limit(lambda_dr, w, p50.P, p50.R_s, p50.R_r, p50.L_r, p50.L_m)
        assert math.isclose(T_pkg, float(f_bound(w)), rel_tol=1e-9), (w, T_pkg)
    # inside the omega_e >= 0 bound at every speed above break-even
    ws = np.linspace(w_be_num, 200.0, 200)
    T_pow = power_torque_limit(lambda_dr, ws, p50.P, p50.R_s, p50.R_r, p50.L_r, p50.L_m)
    assert np.all(T_pow < regenerative_torque_limit(lambda_dr, ws * p50.P / 2, p50.P, p50.R_r))
    T_max = 400.0
    w_400 = (a_num * T_max**2 + c_num) / T_max  # P_in(-T_max) = 0
    return {
        "P_in": P_in,
        "a": a,
        "c": c,
        "bound": bound,
        "w_be": w_be,
        "a_num": a_num,
        "c_num": c_num,
        "w_be_num": w_be_num,
        "T_be_num": w_be_num / (2.0 * a_num),
        "w_400": w_400,
    }
