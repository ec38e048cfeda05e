"""Chapter 4 of the book: hybrid braking (both machines on one shaft), the numbers and figures.

Generated from the chapter's cells and kept in their order: :class:`HybridStudy` runs the
scenarios once (``run("regen")``, ``run("hybrid")`` and their guard-off variants), and each
``cell_<n>`` method computes what the chapter's cell ``n`` states (glue values in
:attr:`HybridStudy.values`), draws its figure (returned) and records the model checks that
used to be asserts of the notebook in :attr:`HybridStudy.checks` (``tests/integration``
asserts them). Text the chapter prints is collected by :meth:`HybridStudy.text`.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd
import sympy as sp

from hbrake import plotting
from hbrake.assumptions import register, thesis_inputs
from hbrake.battery import BatteryModel, it_from_soc, thesis_pack_aux, thesis_pack_main
from hbrake.control import regenerative_torque_limit
from hbrake.glue import rounded
from hbrake.machine import thesis_table_ii, thesis_table_iii
from hbrake.scenarios import resolve, run
from hbrake.thesis import TOLERANCE, thesis_values
from hbrake.vehicle import thesis_table_i, vehicle_speed


class HybridStudy:
    """The computations of the hybrid-braking chapter, cell by cell.

    Call the ``cell_<n>`` methods in increasing ``n`` (:meth:`run_all` does): each uses
    what the earlier ones computed.

    Attributes
    ----------
    values : dict
        Glue name to value (floats rounded by :func:`hbrake.book_values.glue_all`).
    checks : list of tuple
        Each model check and whether it holds, as ``(name, holds)`` pairs.
    """

    def __init__(self):
        plotting.style()
        self.values: dict = {}
        self.checks: list = []
        self._text: list = []

    def gl(self, name, x, sig=6):
        """Record the glue value ``name``."""
        self.values[name] = rounded(x, sig)

    def check(self, ok, what="", label=None):
        """Record a model check (its source text and whether it holds)."""
        self.checks.append((label if label is not None else str(what), bool(ok)))

    def say(self, *args):
        """Record a line of printed text."""
        self._text.append(" ".join(str(a) for a in args))

    def text(self) -> str:
        """The text recorded since the last call."""
        out, self._text = "\n".join(self._text), []
        return out

    def failed(self) -> list:
        """The checks that do not hold."""
        return [what for what, ok in self.checks if not ok]

    def run_all(self):
        """Run every cell method in order; return the figures (closed)."""
        import matplotlib.pyplot as plt

        figs = []
        for name in sorted(
            (n for n in dir(self) if n.startswith("cell_")), key=lambda n: int(n.split("_")[1])
        ):
            fig = getattr(self, name)()
            if fig is not None:
                figs.append(fig)
                plt.close(fig)
        return figs

    def cell_3(self):
        """Cell 3 of the chapter."""
        reg, tin = register(), thesis_inputs()
        v_h = resolve("hybrid")
        veh = thesis_table_i()
        aux_m = thesis_table_iii()
        J_main, J_aux, J_veh = v_h["machine_main.J"], v_h["machine_aux.J"], veh.J_shaft
        self.gl("J_main", J_main)
        self.gl("J_aux", J_aux)
        self.gl("J_veh", J_veh)
        self.gl("J_total", J_main + J_aux + J_veh)
        self.gl("T_max", v_h["foc.T_max"])
        self.gl("t_brake", v_h["foc.t_brake"])
        self.gl("decel_cmd", v_h["foc.decel_cmd"])
        self.gl("omega_m_cmd", v_h["foc.omega_m_cmd"])
        self.gl("aux_omega_b", aux_m.omega_b)
        self.gl("aux_R_r", aux_m.R_r)
        self.gl("R_ext", v_h["hybrid.R_ext"] * v_h["hybrid.R_ext_referred"])
        self.gl("engage_fraction", v_h["hybrid.engage_fraction"])
        EN_FRAC = 0.3  # the late-engagement variant (below)
        self.gl("en_frac", EN_FRAC)
        self.gl("en_frac_pct", 100 * EN_FRAC)
        pk_main, pk_aux = thesis_pack_main(), thesis_pack_aux()
        self.gl("stepdown_ratio", pk_aux.V_nom / pk_main.V_nom)
        self.gl("main_V_nom", pk_main.V_nom)
        self.gl("aux_V_nom", pk_aux.V_nom)
        self.gl("aux_Q", pk_aux.Q)
        self.gl("tv_R_ext", tin["hybrid.R_ext"].value)  # §4.2: "around 8 ohm" (a thesis input)
        self.gl("soc0", v_h["foc.soc0"])
        self.check(
            v_h["hybrid.aux_supply"] == "stepdown" and v_h["foc.coupling"] == "power",
            'v_h["hybrid.aux_supply"] == "stepdown" and v_h["foc.coupling"] == "power"',
        )
        self.check(v_h["foc.omega_e_guard"] == "on", 'v_h["foc.omega_e_guard"] == "on"')

        # Eq. ch4-guard. Rotor q-axis voltage equation in the synchronous frame (short-circuited
        # rotor) with lambda_qr = 0 (eq. 3.3), so that i_qr = -L_m/L_r i_qs, and eq. 3.7 for i_qs.
        T_e, w_r, w_e, R_r, P, lam, L_r, L_m, i_qs = sp.symbols(
            "T_e omega_r omega_e R_r P lambda_dr L_r L_m i_qs", real=True
        )
        i_qr = -L_m / L_r * i_qs
        rotor_q = sp.Eq(0, R_r * i_qr + (w_e - w_r) * lam)
        w_e_sol = sp.solve(rotor_q, w_e)[0].subs(i_qs, 4 / (3 * P) * L_r / L_m * T_e / lam)
        self.check(
            sp.simplify(w_e_sol - (w_r + 4 * R_r / (3 * P) * T_e / lam**2)) == 0,
            "sp.simplify(w_e_sol - (w_r + 4 * R_r / (3 * P) * T_e / lam**2)) == 0",
        )
        T_bound = sp.solve(sp.Eq(w_e_sol, 0), T_e)[0]
        self.check(
            sp.simplify(T_bound + sp.Rational(3, 2) * P / 2 * lam**2 * w_r / R_r) == 0,
            "sp.simplify(T_bound + sp.Rational(3, 2) * P / 2 * lam**2 * w_r / R_r) == 0",
        )
        # ... and dw_e/dT_e > 0, so omega_e >= 0 is T_e >= T_bound.
        self.check(
            sp.simplify(sp.diff(w_e_sol, T_e) - 4 * R_r / (3 * P * lam**2)) == 0,
            "sp.simplify(sp.diff(w_e_sol, T_e) - 4 * R_r / (3 * P * lam**2)) == 0",
        )

        m_main = thesis_table_ii()  # rotor flux reference: foc.flux_pu x (L_m/L_s) V_phase_peak/omega_b
        lam_dr = v_h["foc.flux_pu"] * m_main.L_m / m_main.L_s * m_main.V_phase_peak / m_main.omega_b
        pp = m_main.P // 2
        self.check(m_main.P == aux_m.P, "m_main.P == aux_m.P")
        self.gl("n_poles", m_main.P)
        k_guard = regenerative_torque_limit(lam_dr, pp * 1.0, m_main.P, m_main.R_r)  # per rad/s of w_m
        num = {P: m_main.P, lam: lam_dr, R_r: m_main.R_r, w_r: pp * 20.0}
        self.check(
            abs(-float(T_bound.subs(num)) - 20.0 * k_guard) < 1e-9 * k_guard,
            "abs(-float(T_bound.subs(num)) - 20.0 * k_guard) < 1e-9 * k_guard",
        )
        w_guard = v_h["foc.T_max"] / k_guard
        self.gl("lam_dr", lam_dr)
        self.gl("flux_pu", v_h["foc.flux_pu"])
        self.gl("main_R_r", m_main.R_r)
        self.gl("k_guard", k_guard)
        self.gl("w_guard", w_guard)
        self.gl("omega_stop", v_h["foc.omega_stop"])
        self.gl("v_stop_kmh", 3.6 * vehicle_speed(veh, v_h["foc.omega_stop"]))

        for name in (
            "hybrid.aux_supply",
            "hybrid.engage_fraction",
            "hybrid.R_ext",
            "hybrid.R_ext_referred",
            "hybrid.voltage_ratio",
            "machine_aux.J",
            "foc.decel_cmd",
            "foc.coupling",
            "foc.omega_e_guard",
            "foc.omega_stop",
        ):
            e = reg.get(name) or tin[name]
            unit = "" if e.unit == "-" else f" {e.unit}"
            self.say(f"{name} = {e.value}{unit}   [{e.kind}; {e.source}]")
            if e.section == "hybrid":  # the others' reasons: assumptions page
                self.say(textwrap.fill(e.reason, 88, initial_indent="    ", subsequent_indent="    "))
        self.__dict__.update(EN_FRAC=EN_FRAC, k_guard=k_guard, unit=unit, v_h=v_h, veh=veh, w_guard=w_guard)

    def cell_5(self):
        """Cell 5 of the chapter."""
        v_h = self.v_h
        GUARD_OFF = {"foc.omega_e_guard": "off"}
        res = {
            "R": run("regen"),
            "H": run("hybrid"),
            "R0": run("regen", GUARD_OFF),
            "H0": run("hybrid", GUARD_OFF),
        }
        fr, fh, fr0, fh0 = (res[k].frame for k in ("R", "H", "R0", "H0"))
        mr, mh, mr0, mh0 = (res[k].metrics for k in ("R", "H", "R0", "H0"))
        t_b = mh["t_brake_s"]
        self.check(
            mr["t_brake_s"] == t_b and res["R"].parameters["foc.decel_cmd"] == v_h["foc.decel_cmd"],
            'mr["t_brake_s"] == t_b and res["R"].parameters["foc.decel_cmd"] == v_h["foc.decel_cmd"]',
        )
        self.check(
            res["H0"].parameters["foc.omega_e_guard"] == "off" and mh0["t_brake_s"] == t_b,
            'res["H0"].parameters["foc.omega_e_guard"] == "off" and mh0["t_brake_s"] == t_b',
        )
        for r in res.values():
            self.check(
                r.metrics["ledger_residual"] < 1e-6,
                r.metrics["ledger_residual"],
                'r.metrics["ledger_residual"] < 1e-6',
            )

        # Machine shares of the battery current (power coupling): P_in / V_batt, eq. ch4-i-power.
        fh = fh.assign(i_main_A=fh.p_in_main_W / fh.v_batt_V, i_aux_A=fh.p_in_aux_W / fh.v_batt_V)
        self.check(
            np.allclose(fh.i_main_A + fh.i_aux_A, fh.i_batt_A, rtol=1e-9, atol=1e-6),
            "np.allclose(fh.i_main_A + fh.i_aux_A, fh.i_batt_A, rtol=1e-9, atol=1e-6)",
        )

        def braking(f, m):
            return f[(f.time_s >= m["t_brake_s"]) & (f.time_s <= m["t_stop_s"])]

        bh, br, bh0 = braking(fh, mh), braking(fr, mr), braking(fh0, mh0)
        on = bh.slip_aux.notna()
        self.check(
            on.any() and (bh.slip_aux[on] >= 1.0 - 1e-9).all(),
            "on.any() and (bh.slip_aux[on] >= 1.0 - 1e-9).all()",
        )

        self.say(f"{'':<30}{'R (regen only)':>15}{'H (hybrid)':>11}{'R, bound off':>14}{'H, bound off':>14}")
        for label, key, fmt in (
            ("stop t_stop (s)", "t_stop_s", ".3f"),
            ("braking duration (s)", "braking_duration_s", ".3f"),
            ("stopping distance (m)", "stopping_distance_m", ".2f"),
            ("peak braking torque (N m)", "torque_peak_braking_nm", ".1f"),
            ("peak charge current (A)", "i_batt_peak_charge_a", ".1f"),
            ("peak charge power (kW)", "p_batt_peak_charge_w", ".2f"),
            ("SOC at the brake command (%)", "soc_start_pct", ".4f"),
            ("SOC at the end (%)", "soc_end_pct", ".4f"),
        ):
            s = 1e-3 if key.endswith("_w") else 1.0
            self.say(
                f"{label:<30}"
                + "".join(f"{m_[key] * s:>{w}{fmt}}" for m_, w in ((mr, 15), (mh, 11), (mr0, 14), (mh0, 14)))
            )
        self.__dict__.update(
            bh=bh,
            bh0=bh0,
            br=br,
            braking=braking,
            fh=fh,
            fh0=fh0,
            fr=fr,
            fr0=fr0,
            key=key,
            mh=mh,
            mh0=mh0,
            mr=mr,
            mr0=mr0,
            r=r,
            res=res,
            t_b=t_b,
        )

    def cell_6(self):
        """Cell 6 of the chapter."""
        fh, fr, veh = self.fh, self.fr, self.veh
        TV = thesis_values().set_index("id")
        # the values the thesis states about Figs 4.2-4.7 and regeneration alone, glued as tv_<id>
        for rid in TV.index[TV.scenario.isin(("regen", "hybrid"))]:
            self.gl(f"tv_{rid}", TV.loc[rid, "value"])
        self.gl("tv_hyb_p_peak_kw", TV.loc["hyb_p_peak", "value"] / 1e3)

        def mark(ax, row_id, kind="level", scale=1.0, unit=None, tag=None, at=None, band=False):
            # Draw one row of data/thesis_values.csv on ax (value scaled into the axis' unit).
            r = TV.loc[row_id]
            v = float(r["value"]) * scale
            u = unit or r["unit"]
            where = f"thesis Fig. {r['figure']}" + (f" ({tag})" if tag else "")
            if band:  # an "about" value: the tolerance band of hbrake.thesis
                tol = TOLERANCE[r["reading"]]
                lo, hi = sorted((v * (1 - tol), v * (1 + tol)))
                return plotting.mark_thesis(
                    ax, (lo, hi), kind="level", label=f"{where}: about {v:g} {u} (±{100 * tol:.0f} %)"
                )
            art = plotting.mark_thesis(ax, v, kind=kind, at=at, label=f"{where}: {v:g} {u}")
            if kind == "time":  # event times dash-dotted, levels dashed
                art.set_linestyle("-.")
            return art

        def lab(key, text):
            return plotting.series(key, label=f"{key}: {text}")

        T_END = float(max(fh.time_s.max(), fr.time_s.max()))  # both runs to their hold's end
        k_v = vehicle_speed(veh, 1.0)  # m/s per rad/s of shaft speed (eq. 2.9)
        self.__dict__.update(TV=TV, T_END=T_END, k_v=k_v, lab=lab, mark=mark)

    def cell_8(self):
        """Cell 8 of the chapter."""
        TV, T_END, bh, braking, fh, fh0, fr, fr0, k_v, lab, mark, mh, mh0, mr, mr0, res, t_b, w_guard = (
            self.TV,
            self.T_END,
            self.bh,
            self.braking,
            self.fh,
            self.fh0,
            self.fr,
            self.fr0,
            self.k_v,
            self.lab,
            self.mark,
            self.mh,
            self.mh0,
            self.mr,
            self.mr0,
            self.res,
            self.t_b,
            self.w_guard,
        )
        fig, ax = plotting.new_figure()
        ax.plot(fh.time_s, fh.omega_cmd_rad_s * k_v, **lab("C", "command ω_c"))
        ax.plot(fr.time_s, fr.vehicle_speed_m_s, **lab("R", "regenerative only"))
        ax.plot(fh.time_s, fh.vehicle_speed_m_s, **lab("H", "hybrid (regen + plug)"))
        ax.plot(
            fr0.time_s,
            fr0.vehicle_speed_m_s,
            **plotting.series("R", linestyle=":", lw=1.2, label="R: bound off"),
        )
        ax.plot(
            fh0.time_s,
            fh0.vehicle_speed_m_s,
            **plotting.series("H", linestyle=":", lw=1.2, label="H: bound off"),
        )
        mark(ax, "hyb_speed_initial", kind="point", at=0.0, unit="m/s")
        mark(ax, "hyb_t_brake", kind="time", tag="brake")
        mark(ax, "hyb_t_stop", kind="time", tag="stop")
        plotting.label_axes(ax, "time t (s)", "vehicle speed V_x (m/s)")
        sec = ax.secondary_yaxis("right", functions=(lambda v: v / k_v, lambda w: w * k_v))
        sec.set_ylabel("shaft speed ω_m (rad/s)")
        ax.set_xlim(0.0, T_END)
        ax.set_title("Fig. 4.2 — vehicle speed with hybrid braking")
        ax.legend(loc="upper left", fontsize=8)

        self.gl("v_brake", bh.vehicle_speed_m_s.iloc[0])
        self.gl("v_brake_kmh", 3.6 * float(bh.vehicle_speed_m_s.iloc[0]))
        self.gl("w_brake", float(bh.omega_m_rad_s.iloc[0]))
        self.gl("H_t_stop", mh["t_stop_s"])
        self.gl("R_t_stop", mr["t_stop_s"])
        self.gl("H_dur", mh["braking_duration_s"])
        self.gl("R_dur", mr["braking_duration_s"])
        self.gl("dur_cut_pct", 100.0 * (1.0 - mh["braking_duration_s"] / mr["braking_duration_s"]))
        self.gl("H_dist", mh["stopping_distance_m"])
        self.gl("R_dist", mr["stopping_distance_m"])
        self.gl("th_t_stop", TV.loc["hyb_t_stop", "value"])
        self.gl("th_t_stop_ratio", mh["t_stop_s"] / TV.loc["hyb_t_stop", "value"])
        self.gl("th_t_stop_tol", 100.0 * TV.loc["hyb_t_stop", "tolerance"])
        th_lb = TV.loc["regen_braking_duration_lb", "value"]  # "more than 3 s" (Fig. 3.13)
        self.gl("th_regen_lb", th_lb)

        def t_at_guard(f, m):
            # First braking sample at or below the speed where eq. ch4-guard reaches T_m.
            b = braking(f, m)
            return float(b.time_s[b.omega_m_rad_s <= w_guard].iloc[0])

        phase = {
            k: (
                t_at_guard(res[k].frame, res[k].metrics) - t_b,
                res[k].metrics["t_stop_s"] - t_at_guard(res[k].frame, res[k].metrics),
            )
            for k in ("R", "H", "R0", "H0")
        }
        self.gl("H_t_above", phase["H"][0])
        self.gl("R_t_above", phase["R"][0])
        self.gl("H_t_below", phase["H"][1])
        self.gl("R_t_below", phase["R"][1])
        gain, gain_below = mr["t_stop_s"] - mh["t_stop_s"], phase["R"][1] - phase["H"][1]
        self.gl("H_gain_ms", 1e3 * gain)
        self.gl("gain_below_pct", 100.0 * gain_below / gain)
        self.gl("H0_t_stop", mh0["t_stop_s"])
        self.gl("R0_dur", mr0["braking_duration_s"])
        self.gl("H_late_s", mh["t_stop_s"] - TV.loc["hyb_t_stop", "value"])
        tol_stop = TV.loc["hyb_t_stop", "tolerance"]
        self.gl("th_t_stop_band_s", tol_stop * TV.loc["hyb_t_stop", "value"])
        # Regeneration alone takes more than 3 s; the hybrid stop misses 5 s +-10 %; the bound-off
        # hybrid would make it, but regeneration alone then takes less than 3 s.
        self.check(
            mr["braking_duration_s"] > th_lb > mr0["braking_duration_s"],
            'mr["braking_duration_s"] > th_lb > mr0["braking_duration_s"]',
        )
        self.check(
            mh["t_stop_s"] / TV.loc["hyb_t_stop", "value"] - 1.0 > tol_stop,
            'mh["t_stop_s"] / TV.loc["hyb_t_stop", "value"] - 1.0 > tol_stop',
        )
        self.check(
            abs(mh0["t_stop_s"] / TV.loc["hyb_t_stop", "value"] - 1.0) <= tol_stop,
            'abs(mh0["t_stop_s"] / TV.loc["hyb_t_stop", "value"] - 1.0) <= tol_stop',
        )
        # Above the guard speed the bound does not act: both phases there are the same on and off.
        self.check(
            abs(phase["H"][0] - phase["H0"][0]) < 1e-9 and abs(phase["R"][0] - phase["R0"][0]) < 1e-9,
            'abs(phase["H"][0] - phase["H0"][0]) < 1e-9 and abs(phase["R"][0] - phase["R0"][0]) < 1e-9',
        )
        self.check(gain_below > 0.5 * gain > 0.0, "gain_below > 0.5 * gain > 0.0")
        self.__dict__.update(gain=gain, phase=phase)
        return fig

    def cell_11(self):
        """Cell 11 of the chapter."""
        TV, T_END, bh, fh, fr, lab, mark, mh, mr, t_b, v_h = (
            self.TV,
            self.T_END,
            self.bh,
            self.fh,
            self.fr,
            self.lab,
            self.mark,
            self.mh,
            self.mr,
            self.t_b,
            self.v_h,
        )
        ZOOM, LATE = 0.6, 0.5  # s after the brake command: the zoom panel; "after the transient"
        self.gl("zoom_s", ZOOM)
        self.gl("late_s", LATE)
        fig, axs = plotting.new_figure(1, 2, sharex=False)
        for ax, (t0, t1) in zip(axs, ((0.0, T_END), (t_b - 0.05, t_b + ZOOM)), strict=True):
            ax.plot(fr.time_s, fr.T_e_total_Nm, **lab("R", "regenerative only"))
            ax.plot(fh.time_s, fh.T_e_total_Nm, **lab("H", "hybrid, total"))
            ax.plot(
                fh.time_s,
                fh.T_e_main_Nm,
                **plotting.series("H", linestyle="--", lw=1.2, label="H: main motor (regen)"),
            )
            ax.plot(
                fh.time_s,
                fh.T_e_aux_Nm,
                **plotting.series(
                    "H", linestyle="-.", lw=1.2, color=plotting.COLOURS[3], label="H: auxiliary motor (plug)"
                ),
            )
            mark(ax, "hyb_torque_peak", tag="H")
            mark(ax, "regen_torque_peak_4_3", tag="R")
            ax.axhline(
                -v_h["foc.T_max"],
                color="#777777",
                lw=0.8,
                ls=":",
                label=f"torque limit −T_m, Table I: −{v_h['foc.T_max']:g} N m",
            )
            ax.set_xlim(t0, t1)
            plotting.label_axes(ax, "time t (s)", "torque T_e (N m)")
        axs[0].set_title("Fig. 4.3 — torque with hybrid braking")
        axs[1].set_title("after the brake command (zoom)")
        axs[0].legend(loc="lower left", fontsize=7)

        i_tot, i_aux = bh.T_e_total_Nm.idxmin(), bh.T_e_aux_Nm.idxmin()
        self.gl("H_T_peak", mh["torque_peak_braking_nm"])
        self.gl("H_T_main_peak", mh["torque_peak_braking_main_nm"])
        self.gl("H_T_aux_peak", mh["torque_peak_braking_aux_nm"])
        self.gl("R_T_peak", mr["torque_peak_braking_nm"])
        self.gl("H_t_T_peak_ms", 1e3 * (bh.time_s[i_tot] - t_b))
        self.gl("H_t_T_aux_ms", 1e3 * (bh.time_s[i_aux] - t_b))
        self.gl("H_T_main_at_peak", bh.T_e_main_Nm[i_tot])
        self.gl("H_T_aux_at_peak", bh.T_e_aux_Nm[i_tot])
        late = bh[bh.time_s >= t_b + LATE]
        P_max, T_max = v_h["foc.P_max"], v_h["foc.T_max"]
        self.gl("P_max_kw", P_max / 1e3)
        self.gl("T_lim_brake", P_max / float(bh.omega_m_rad_s.iloc[0]))
        self.gl("w_corner", P_max / T_max)
        at_lim = bh[bh.T_e_main_Nm <= -0.999 * T_max].iloc[0]
        self.gl("H_t_main_lim_ms", 1e3 * (at_lim.time_s - t_b))
        self.gl("w_380", P_max / -TV.loc["regen_torque_peak_4_3", "value"])
        self.gl("H_T_aux_late_hi", late.T_e_aux_Nm.max())
        self.gl("H_T_aux_late_lo", late.T_e_aux_Nm.min())
        self.gl(
            "th_T_aux_implied", TV.loc["hyb_torque_peak", "value"] - TV.loc["regen_torque_peak_4_3", "value"]
        )
        self.gl("H_T_ratio", mh["torque_peak_braking_nm"] / TV.loc["hyb_torque_peak", "value"])
        self.gl("R_T_ratio", mr["torque_peak_braking_nm"] / TV.loc["regen_torque_peak_4_3", "value"])
        self.__dict__.update(P_max=P_max, T_max=T_max)
        return fig

    def cell_14(self):
        """Cell 14 of the chapter."""
        T_max, bh, bh0, br, k_guard, lab, mark, mh, mh0, mr, phase, t_b, w_guard = (
            self.T_max,
            self.bh,
            self.bh0,
            self.br,
            self.k_guard,
            self.lab,
            self.mark,
            self.mh,
            self.mh0,
            self.mr,
            self.phase,
            self.t_b,
            self.w_guard,
        )
        t_guard = t_b + phase["H"][0]  # the hybrid run reaches w_guard
        t0, t1 = t_b - 0.1, max(mh["t_stop_s"], mr["t_stop_s"], mh0["t_stop_s"]) + 0.1
        fig, axs = plotting.new_figure(3, 1, figsize=(7.0, 8.0))
        ax = axs[0]
        for b, ls, tag in ((bh, "-", ""), (bh0, ":", ", bound off")):
            ax.plot(
                b.time_s,
                b.T_e_main_Nm,
                **plotting.series("H", linestyle=ls, label=f"H: main motor (regen){tag}"),
            )
            ax.plot(
                b.time_s,
                b.T_e_aux_Nm,
                **plotting.series(
                    "H", linestyle=ls, color=plotting.COLOURS[3], label=f"H: auxiliary motor (plug){tag}"
                ),
            )
        bound = -np.minimum(T_max, k_guard * bh.omega_m_rad_s)
        ax.plot(bh.time_s, bound, color="#777777", lw=0.8, ls="--", label="−min(T_m, bound of eq. ch4-guard)")
        mark(ax, "hyb_t_stop", kind="time", tag="stop")
        ax.plot([], [], color="#777777", lw=0.8, label=f"ω_m = {w_guard:.1f} rad/s (bound = T_m)")
        plotting.label_axes(ax, "time t (s)", "torque T_e (N m)")
        ax.set_title("The final retardation: torque shares over the stop (§4.3)")
        ax.legend(loc="lower right", fontsize=7)
        ax = axs[1]
        share = {}
        for key, b, ls in (("H", bh, "-"), ("H0", bh0, ":")):
            s = b[b.time_s >= t_b + 0.05]
            share[key] = s.T_e_aux_Nm / s.T_e_total_Nm
            ax.plot(
                s.time_s,
                100 * share[key],
                **plotting.series(
                    "H",
                    linestyle=ls,
                    color=plotting.COLOURS[3],
                    label="auxiliary share" + ("" if key == "H" else ", bound off"),
                ),
            )
        mark(ax, "hyb_t_stop", kind="time", tag="stop")
        plotting.label_axes(ax, "time t (s)", "auxiliary share (%)")
        ax.set_ylim(0.0, 100.0)
        ax.legend(loc="upper left", fontsize=7)
        ax = axs[2]
        ax.plot(br.time_s, br.omega_e_main_rad_s, **lab("R", "regenerative only"))
        for b, ls, tag in ((bh, "-", ""), (bh0, ":", ", bound off")):
            ax.plot(
                b.time_s,
                b.omega_e_main_rad_s,
                **plotting.series("H", linestyle=ls, label=f"H: main motor{tag}"),
            )
        ax.axhline(0.0, color="#777777", lw=0.8)
        plotting.label_axes(ax, "time t (s)", "ω_e, main motor (rad/s)")
        ax.legend(loc="upper right", fontsize=7)
        for ax in axs:
            ax.axvline(t_guard, color="#777777", lw=0.8)
            ax.set_xlim(t0, t1)
        for ax in axs[:2]:
            ax.set_xlabel("")

        hi, lo = bh[bh.omega_m_rad_s > w_guard], bh[bh.omega_m_rad_s <= w_guard]
        hi0, lo0 = bh0[bh0.omega_m_rad_s > w_guard], bh0[bh0.omega_m_rad_s <= w_guard]

        def aux_impulse_share(b):
            # The auxiliary motor's share of the braking impulse (integral of the torque).
            t = b.time_s.to_numpy()
            ia, im = np.trapezoid(b.T_e_aux_Nm, t), np.trapezoid(b.T_e_main_Nm, t)
            return ia / (ia + im)

        cross = bh[(bh.time_s > t_b + 0.1) & (bh.T_e_aux_Nm < bh.T_e_main_Nm)].iloc[0]
        self.gl("H_t_guard", t_guard)
        self.gl("H_imp_above_pct", 100 * aux_impulse_share(hi))
        self.gl("H_imp_below_pct", 100 * aux_impulse_share(lo))
        self.gl("H0_imp_below_pct", 100 * aux_impulse_share(lo0))
        self.gl("we_rest", lo.omega_e_main_rad_s.abs().max())
        self.gl("H_T_aux_low_lo", lo.T_e_aux_Nm.min())
        self.gl("H_T_aux_low_hi", lo.T_e_aux_Nm.max())
        self.gl("H_w_cross", cross.omega_m_rad_s)
        self.gl("H_t_cross", cross.time_s)
        self.gl("H_share_end_pct", 100 * share["H"].iloc[-1])
        self.gl("H0_share_end_pct", 100 * share["H0"].iloc[-1])
        self.gl("H_T_main_end", float(bh.T_e_main_Nm.iloc[-1]))
        self.gl("H_T_aux_end", float(bh.T_e_aux_Nm.iloc[-1]))
        self.gl("H0_we_min", bh0.omega_e_main_rad_s.min())
        self.gl("H0_p_main_end_kw", float(bh0.p_in_main_W.iloc[-1]) / 1e3)

        # Above the guard speed the bound does not act: the runs with it on and off are the same.
        n = len(hi)
        self.check(
            len(hi0) == n
            and np.allclose(hi.T_e_main_Nm.to_numpy(), hi0.T_e_main_Nm.to_numpy(), rtol=1e-6, atol=1e-6),
            "len(hi0) == n and np.allclose(hi.T_e_main_Nm.to_numpy(), hi0.T_e_main_Nm.to_numpy(),\n                                     rtol=1e-6, atol=1e-6)",  # noqa: E501
        )
        # Below it (bound on) the field is at rest and the main motor's torque is the bound,
        # proportional to the speed; the plugged machine's torque is nearly steady.
        self.check(lo.omega_e_main_rad_s.abs().max() <= 0.01, "lo.omega_e_main_rad_s.abs().max() <= 0.01")
        well = lo[lo.omega_m_rad_s <= 0.98 * w_guard]
        self.check(
            np.allclose(well.T_e_main_Nm, -k_guard * well.omega_m_rad_s, rtol=0.01),
            "np.allclose(well.T_e_main_Nm, -k_guard * well.omega_m_rad_s, rtol=0.01)",
        )
        self.check(
            lo.T_e_aux_Nm.max() - lo.T_e_aux_Nm.min() < 0.2 * abs(lo.T_e_aux_Nm.mean()),
            "lo.T_e_aux_Nm.max() - lo.T_e_aux_Nm.min() < 0.2 * abs(lo.T_e_aux_Nm.mean())",
        )
        # Plugging brings about the final retardation (bound on), and not with the bound off, where
        # the main motor's field reverses (it plugs) and it keeps T_m to the cut.
        self.check(
            share["H"].iloc[-1] > 0.5 > 0.2 > share["H0"].iloc[-1],
            'share["H"].iloc[-1] > 0.5 > 0.2 > share["H0"].iloc[-1]',
        )
        self.check(
            aux_impulse_share(lo) > aux_impulse_share(hi) > aux_impulse_share(lo0),
            "aux_impulse_share(lo) > aux_impulse_share(hi) > aux_impulse_share(lo0)",
        )
        self.check(
            bh0.omega_e_main_rad_s.min() < -1.0 and abs(bh0.T_e_main_Nm.iloc[-1] / T_max + 1.0) < 1e-3,
            "bh0.omega_e_main_rad_s.min() < -1.0 and abs(bh0.T_e_main_Nm.iloc[-1] / T_max + 1.0) < 1e-3",
        )
        self.__dict__.update(b=b)
        return fig

    def cell_17(self):
        """Cell 17 of the chapter."""
        TV, T_END, bh, bh0, br, fh, fh0, fr, lab, mark, mh, mh0, w_guard = (
            self.TV,
            self.T_END,
            self.bh,
            self.bh0,
            self.br,
            self.fh,
            self.fh0,
            self.fr,
            self.lab,
            self.mark,
            self.mh,
            self.mh0,
            self.w_guard,
        )
        fig, ax = plotting.new_figure()
        ax.plot(fr.time_s, fr.v_batt_V, **lab("R", "regenerative only"))
        ax.plot(fh.time_s, fh.v_batt_V, **lab("H", "hybrid"))
        ax.plot(
            fh0.time_s,
            fh0.v_batt_V,
            **plotting.series("H", linestyle=":", lw=1.2, label="H: hybrid, bound off"),
        )
        mark(ax, "hyb_v_batt_max", tag="H")
        mark(ax, "hyb_v_dip_time", kind="time", tag="dip")
        mark(ax, "hyb_t_brake", kind="time", tag="brake")
        ax.set_xlim(0.0, T_END)
        plotting.label_axes(ax, "time t (s)", "battery voltage V_batt (V)")
        ax.set_title("Fig. 4.4 — battery voltage with hybrid braking")
        ax.legend(loc="center left", fontsize=8)

        pack = thesis_pack_main()
        bat = BatteryModel(pack)
        it_b = it_from_soc(pack, mh["soc_start_pct"] / 100.0)
        self.gl("v_t0", float(fh.v_batt_V.iloc[0]))
        self.gl("H_v_brake", mh["v_batt_before_brake_v"])
        self.gl("H_v_max_brk", mh["v_batt_max_braking_v"])
        # The metric is the peak located on the solution: at least the output grid's.
        self.check(
            mh["v_batt_max_braking_v"] >= bh.v_batt_V.max(), 'mh["v_batt_max_braking_v"] >= bh.v_batt_V.max()'
        )
        th_v = TV.loc["hyb_v_batt_max", "value"]
        tol_v = TOLERANCE[TV.loc["hyb_v_batt_max", "reading"]]
        self.gl("H_v_ratio", mh["v_batt_max_braking_v"] / th_v)
        self.gl("tol_v_pct", 100.0 * tol_v)
        self.gl("tol_v_V", tol_v * th_v)
        self.gl("H_v_rise", mh["v_batt_max_braking_v"] - mh["v_batt_before_brake_v"])
        k_vmin, k_imax = bh.v_batt_V.idxmin(), bh.i_batt_A.idxmax()
        self.gl("H_t_v_min", bh.time_s[k_vmin])
        self.gl("H0_v_min", bh0.v_batt_V.min())
        self.gl("H0_t_v_min", bh0.time_s[bh0.v_batt_V.idxmin()])
        # A level within the band, but hardly a rise; the sag bottoms out with the discharge peak,
        # at the guard speed; with the bound off it goes on to the cut.
        self.check(
            abs(mh["v_batt_max_braking_v"] / th_v - 1.0) <= tol_v,
            'abs(mh["v_batt_max_braking_v"] / th_v - 1.0) <= tol_v',
        )
        self.check(
            max(f.v_batt_V.max() - f.v_batt_V.min() for f in (fh, fr)) < tol_v * th_v,
            "max(f.v_batt_V.max() - f.v_batt_V.min() for f in (fh, fr)) < tol_v * th_v",
        )
        self.check(
            0.0
            < mh["v_batt_max_braking_v"] - mh["v_batt_before_brake_v"]
            < 0.1 * (th_v - mh["v_batt_before_brake_v"]),
            '0.0 < mh["v_batt_max_braking_v"] - mh["v_batt_before_brake_v"] < 0.1 * (th_v - mh["v_batt_before_brake_v"])',  # noqa: E501
        )
        self.check(
            mh["v_batt_max_braking_v"] < mh["v_batt_max_v"] == float(fh.v_batt_V.iloc[0]),
            'mh["v_batt_max_braking_v"] < mh["v_batt_max_v"] == float(fh.v_batt_V.iloc[0])',
        )
        self.check(
            abs(bh.time_s[k_vmin] - bh.time_s[k_imax]) < 2e-3,
            "abs(bh.time_s[k_vmin] - bh.time_s[k_imax]) < 2e-3",
        )
        self.check(
            abs(bh.omega_m_rad_s[k_vmin] / w_guard - 1.0) < 0.01,
            "abs(bh.omega_m_rad_s[k_vmin] / w_guard - 1.0) < 0.01",
        )
        self.check(
            bh0.time_s[bh0.v_batt_V.idxmin()] == mh0["t_stop_s"] and bh0.v_batt_V.min() < bh.v_batt_V.min(),
            'bh0.time_s[bh0.v_batt_V.idxmin()] == mh0["t_stop_s"] and bh0.v_batt_V.min() < bh.v_batt_V.min()',
        )
        self.gl("R_v_max_brk", br.v_batt_V.max())
        self.gl("H_v_min_brk", bh.v_batt_V.min())
        self.gl("H_v_max_run", mh["v_batt_max_v"])
        self.gl("pack_R", pack.R)
        self.gl("pack_tau", pack.tau)
        i_H, i_R = TV.loc["hyb_i_peak", "value"], TV.loc["regen_i_peak_4_5", "value"]  # -60 A, -135 A
        self.gl("v_settled_60", bat.voltage(i_H, i_H, it_b))
        self.gl("v_instant_60", bat.voltage(i_H, 0.0, it_b))
        self.gl("v_instant_135", bat.voltage(i_R, 0.0, it_b))
        return fig

    def cell_20(self):
        """Cell 20 of the chapter."""
        TV, T_END, bh, bh0, br, braking, fh, fh0, fr, lab, mark, mh, mr, w_guard = (
            self.TV,
            self.T_END,
            self.bh,
            self.bh0,
            self.br,
            self.braking,
            self.fh,
            self.fh0,
            self.fr,
            self.lab,
            self.mark,
            self.mh,
            self.mr,
            self.w_guard,
        )
        fig, axs = plotting.new_figure(2, 1)
        ax = axs[0]
        ax.plot(fr.time_s, fr.i_batt_A, **lab("R", "regenerative only"))
        ax.plot(fh.time_s, fh.i_batt_A, **lab("H", "hybrid, battery"))
        ax.plot(
            fh0.time_s,
            fh0.i_batt_A,
            **plotting.series("H", linestyle=":", lw=1.2, label="H: hybrid, bound off"),
        )
        ax.plot(
            fh.time_s,
            fh.i_main_A,
            **plotting.series("H", linestyle="--", lw=1.2, label="H: main motor's share"),
        )
        ax.plot(
            fh.time_s,
            fh.i_aux_A,
            **plotting.series(
                "H", linestyle="-.", lw=1.2, color=plotting.COLOURS[3], label="H: auxiliary motor's share"
            ),
        )
        mark(ax, "regen_i_peak_4_5", tag="R")
        mark(ax, "hyb_i_peak", tag="H")
        mark(ax, "hyb_i_rise_time", kind="time", tag="rise")
        plotting.label_axes(ax, "time t (s)", "battery current i_batt (A)")
        ax.set_title("Fig. 4.5 — battery current with hybrid braking")
        ax.set_xlabel("")
        ax.legend(loc="upper left", fontsize=7, ncol=2)
        ax = axs[1]
        ax.plot(fr.time_s, fr.i_qs_main_A, **plotting.series("R", label="R: i_qs, main motor"))
        ax.plot(
            fh.time_s,
            fh.i_qs_main_A,
            **plotting.series("H", linestyle="--", lw=1.2, label="H: i_qs, main motor"),
        )
        ax.plot(
            fh.time_s,
            fh.i_qs_aux_A,
            **plotting.series(
                "H", linestyle="-.", lw=1.2, color=plotting.COLOURS[3], label="H: i_qs, auxiliary motor"
            ),
        )
        mark(ax, "regen_i_peak_4_5", tag="R")
        ax.set_xlim(0.0, T_END)
        plotting.label_axes(ax, "time t (s)", "q-axis current i_qs (A)")
        ax.legend(loc="lower left", fontsize=7, ncol=2)

        def discharge_from(f, col, m):
            # First sample after the charge peak of `col` where `col` is positive (discharging).
            b = braking(f, m)
            after = b[b.time_s > b.time_s[b[col].idxmin()]]
            pos = after[after[col] > 0.0]
            return pos.iloc[0] if len(pos) else None

        self.gl("R_i_peak", mr["i_batt_peak_charge_a"])
        self.gl("H_i_peak", mh["i_batt_peak_charge_a"])
        self.gl("H_i_main_min", bh.i_main_A.min())
        self.gl("H_i_aux_max", bh.i_aux_A.max())
        self.gl("R_iqs_min", br.i_qs_main_A.min())
        self.gl("H_iqs_aux_max", bh.i_qs_aux_A.max())
        self.gl("H_i_end", float(bh.i_batt_A.iloc[-1]))
        self.gl("R_i_end", float(br.i_batt_A.iloc[-1]))
        self.gl("i_cut_ratio", mh["i_batt_peak_charge_a"] / mr["i_batt_peak_charge_a"])
        self.gl("th_i_cut_ratio", TV.loc["hyb_i_peak", "value"] / TV.loc["regen_i_peak_4_5", "value"])
        self.gl("R_iqs_ratio", br.i_qs_main_A.min() / TV.loc["regen_i_peak_4_5", "value"])
        x = discharge_from(fr, "i_batt_A", mr)
        self.gl("R_disch_t", x.time_s)
        self.gl("R_disch_w", x.omega_m_rad_s)
        x = discharge_from(fh, "i_main_A", mh)
        self.gl("H_main_disch_t", x.time_s)
        self.gl("H_main_disch_w", x.omega_m_rad_s)
        x = discharge_from(fh, "i_batt_A", mh)
        self.gl("H_disch_t", x.time_s)
        self.gl("H_disch_w", x.omega_m_rad_s)
        k = bh.i_batt_A.idxmax()
        self.gl("H_i_dis_max", bh.i_batt_A[k])
        self.gl("H_t_i_dis_max", bh.time_s[k])
        self.gl("H_w_i_dis_max", bh.omega_m_rad_s[k])
        self.gl("H_i_aux_end", float(bh.i_aux_A.iloc[-1]))
        self.gl("H0_i_end", float(bh0.i_batt_A.iloc[-1]))
        # The discharge peaks where eq. ch4-guard takes over, then falls; at the cut it is mostly the
        # plugged machine's share. With the bound off it rises to the cut.
        self.check(
            abs(bh.omega_m_rad_s[k] / w_guard - 1.0) < 0.01, "abs(bh.omega_m_rad_s[k] / w_guard - 1.0) < 0.01"
        )
        self.check(
            bh.i_batt_A.iloc[-1] < 0.5 * bh.i_batt_A[k] and bh.i_aux_A.iloc[-1] > 0.8 * bh.i_batt_A.iloc[-1],
            "bh.i_batt_A.iloc[-1] < 0.5 * bh.i_batt_A[k] and bh.i_aux_A.iloc[-1] > 0.8 * bh.i_batt_A.iloc[-1]",  # noqa: E501
        )
        self.check(
            bh0.i_batt_A.idxmax() == bh0.index[-1] and bh0.i_batt_A.iloc[-1] > bh.i_batt_A[k],
            "bh0.i_batt_A.idxmax() == bh0.index[-1] and bh0.i_batt_A.iloc[-1] > bh.i_batt_A[k]",
        )
        return fig

    def cell_23(self):
        """Cell 23 of the chapter."""
        P_max, TV, T_END, bh, br, fh, fr, lab, mark, mh, mr = (
            self.P_max,
            self.TV,
            self.T_END,
            self.bh,
            self.br,
            self.fh,
            self.fr,
            self.lab,
            self.mark,
            self.mh,
            self.mr,
        )
        fig, ax = plotting.new_figure()
        ax.plot(fr.time_s, fr.p_batt_W / 1e3, **lab("R", "regenerative only"))
        ax.plot(fh.time_s, fh.p_batt_W / 1e3, **lab("H", "hybrid, battery"))
        ax.plot(
            fh.time_s,
            fh.p_in_main_W / 1e3,
            **plotting.series("H", linestyle="--", lw=1.2, label="H: main motor input"),
        )
        ax.plot(
            fh.time_s,
            fh.p_in_aux_W / 1e3,
            **plotting.series(
                "H", linestyle="-.", lw=1.2, color=plotting.COLOURS[3], label="H: auxiliary motor input"
            ),
        )
        mark(ax, "hyb_p_peak", scale=1e-3, unit="kW", tag="H", band=True)
        mark(ax, "hyb_p_rise_time", kind="time", tag="rise")
        ax.set_xlim(0.0, T_END)
        plotting.label_axes(ax, "time t (s)", "battery power P_batt (kW)")
        ax.set_title("Fig. 4.6 — battery power with hybrid braking")
        ax.legend(loc="upper left", fontsize=7, ncol=2)

        self.gl("H_p_peak_kw", mh["p_batt_peak_charge_w"] / 1e3)
        self.gl("R_p_peak_kw", mr["p_batt_peak_charge_w"] / 1e3)
        self.gl("H_p_aux_max_kw", bh.p_in_aux_W.max() / 1e3)
        self.gl("H_p_ratio", mh["p_batt_peak_charge_w"] / TV.loc["hyb_p_peak", "value"])
        self.gl("H_E_batt_kj", mh["energy_to_battery_j"] / 1e3)
        self.gl("R_E_batt_kj", mr["energy_to_battery_j"] / 1e3)
        self.gl("E_kin_kj", mh["energy_kinetic_at_brake_j"] / 1e3)
        k = br.p_batt_W.idxmin()  # regeneration alone, at its peak charging power
        p_mech = -float(br.T_e_main_Nm[k] * br.omega_m_rad_s[k])
        self.gl("R_p_mech_kw", p_mech / 1e3)
        self.gl("R_p_in_kw", -br.p_batt_W[k] / 1e3)
        self.gl("R_p_loss_pct", 100.0 * (1.0 + br.p_batt_W[k] / p_mech))
        self.check(
            p_mech <= P_max * (1 + 1e-3) and 0.4 < -br.p_batt_W[k] / p_mech < 0.6,
            "p_mech <= P_max * (1 + 1e-3) and 0.4 < -br.p_batt_W[k] / p_mech < 0.6",
        )
        self.check(
            mr["energy_to_battery_j"] < 0.0 and mh["energy_to_battery_j"] < mr["energy_to_battery_j"],
            'mr["energy_to_battery_j"] < 0.0 and mh["energy_to_battery_j"] < mr["energy_to_battery_j"]',
        )
        return fig

    def cell_26(self):
        """Cell 26 of the chapter."""
        T_END, fh, fr, lab, mark, mh, mr = self.T_END, self.fh, self.fr, self.lab, self.mark, self.mh, self.mr
        fig, axs = plotting.new_figure(2, 1)
        ax = axs[0]
        ax.plot(fr.time_s, fr.soc_pct, **lab("R", "regenerative only"))
        ax.plot(fh.time_s, fh.soc_pct, **lab("H", "hybrid"))
        mark(ax, "hyb_soc_start", tag="H, start of braking")
        mark(ax, "hyb_soc_end", tag="H, after braking")
        plotting.label_axes(ax, "time t (s)", "SOC (%)")
        ax.set_title("Fig. 4.7 — battery state of charge with hybrid braking")
        ax.set_xlabel("")
        ax.legend(loc="lower left", fontsize=7, ncol=2)
        ax = axs[1]
        for key, f, m in (("R", fr, mr), ("H", fh, mh)):
            b = f[f.time_s >= m["t_brake_s"]]
            ax.plot(
                b.time_s,
                b.soc_pct - m["soc_start_pct"],
                **lab(key, "regenerative only" if key == "R" else "hybrid"),
            )
        mark(ax, "hyb_soc_change", tag="H")
        mark(ax, "regen_soc_change", tag="R")
        ax.set_xlim(0.0, T_END)
        plotting.label_axes(ax, "time t (s)", "ΔSOC since the brake (% points)")
        ax.legend(loc="lower left", fontsize=7, ncol=2)

        self.gl("H_soc_b", mh["soc_start_pct"])
        self.gl("H_soc_e", mh["soc_end_pct"])
        self.gl("R_soc_b", mr["soc_start_pct"])
        self.gl("R_soc_e", mr["soc_end_pct"])
        self.gl("H_dsoc", mh["soc_end_pct"] - mh["soc_start_pct"])
        self.gl("R_dsoc", mr["soc_end_pct"] - mr["soc_start_pct"])
        self.check(
            mh["soc_end_pct"] - mh["soc_start_pct"] < mr["soc_end_pct"] - mr["soc_start_pct"] < 0.0,
            'mh["soc_end_pct"] - mh["soc_start_pct"] < mr["soc_end_pct"] - mr["soc_start_pct"] < 0.0',
        )
        return fig

    def cell_29(self):
        """Cell 29 of the chapter."""
        EN_FRAC, T_END, mark, res, t_b = self.EN_FRAC, self.T_END, self.mark, self.res, self.t_b
        variants = {
            "R: regen": ("regen", {}),
            "H: hybrid (default)": ("hybrid", {}),
            "H: aux_supply = pack": ("hybrid", {"hybrid.aux_supply": "pack"}),
            "H: engage_fraction = 0.3": ("hybrid", {"hybrid.engage_fraction": EN_FRAC}),
            "H: foc.coupling = thesis": ("hybrid", {"foc.coupling": "thesis"}),
            "R: foc.coupling = thesis": ("regen", {"foc.coupling": "thesis"}),
        }
        runs = {"R: regen": res["R"], "H: hybrid (default)": res["H"]}
        for name, (scen, ov) in variants.items():
            if name not in runs:
                runs[name] = run(scen, ov)
        for r in runs.values():
            self.check(r.metrics["ledger_residual"] < 1e-6, 'r.metrics["ledger_residual"] < 1e-6')

        fig, axs = plotting.new_figure(3, 1)
        styles = {
            "R: regen": plotting.series("R"),
            "H: hybrid (default)": plotting.series("H"),
            "H: aux_supply = pack": dict(color=plotting.COLOURS[2], ls="--"),
            "H: engage_fraction = 0.3": dict(color=plotting.COLOURS[3], ls="-."),
            "H: foc.coupling = thesis": dict(color=plotting.COLOURS[4], ls=":", lw=2.0),
            "R: foc.coupling = thesis": dict(color=plotting.COLOURS[5], ls=":", lw=2.0),
        }
        for name, r in runs.items():
            f = r.frame
            kw = dict(styles[name], label=name)
            axs[0].plot(f.time_s, f.vehicle_speed_m_s, **kw)
            axs[1].plot(f.time_s, f.T_e_total_Nm, **kw)
            axs[2].plot(f.time_s, f.i_batt_A, **kw)
        mark(axs[0], "hyb_t_stop", kind="time", tag="stop")
        tq = [mark(axs[1], "hyb_torque_peak", tag="H"), mark(axs[1], "regen_torque_peak_4_3", tag="R")]
        cu = [mark(axs[2], "regen_i_peak_4_5", tag="R"), mark(axs[2], "hyb_i_peak", tag="H")]
        plotting.label_axes(axs[0], "time t (s)", "V_x (m/s)")
        plotting.label_axes(axs[1], "time t (s)", "T_e, total (N m)")
        plotting.label_axes(axs[2], "time t (s)", "i_batt, main pack (A)")
        axs[2].set_xlim(t_b - 0.2, T_END)
        axs[0].set_title("Variants of hybrid braking (Figs 4.2, 4.3, 4.5)")
        axs[0].legend(loc="upper right", fontsize=7, ncol=2)
        axs[1].legend(handles=tq, loc="center", fontsize=7)
        axs[2].legend(handles=cu, loc="lower left", fontsize=7)
        for ax in axs[:2]:
            ax.set_xlabel("")

        self.__dict__.update(runs=runs)
        return fig

    def cell_31(self):
        """Cell 31 of the chapter."""
        T_max, braking, gain, mh, mr, res, runs, t_b, w_guard = (
            self.T_max,
            self.braking,
            self.gain,
            self.mh,
            self.mr,
            self.res,
            self.runs,
            self.t_b,
            self.w_guard,
        )
        cols = [
            ("t_stop_s", "t_stop", 1.0, 3),
            ("braking_duration_s", "braking", 1.0, 3),
            ("stopping_distance_m", "distance", 1.0, 2),
            ("torque_peak_braking_nm", "peak torque", 1.0, 1),
            ("i_batt_peak_charge_a", "peak charge i", 1.0, 1),
            ("energy_to_battery_j", "E to battery", 1e-3, 1),
            ("energy_loss_main_j", "dissipated main", 1e-3, 1),
            ("energy_loss_aux_j", "dissipated aux", 1e-3, 1),
            ("energy_coupling_mismatch_braking_j", "created by coupling", -1e-3, 1),
        ]
        table_runs = {**runs, "R: bound off": res["R0"], "H: bound off": res["H0"]}
        table = pd.DataFrame(
            {
                name: {lab_: f"{round(r.metrics[k] * s, d) + 0.0:.{d}f}" for k, lab_, s, d in cols}
                for name, r in table_runs.items()
            }
        ).T
        table.index.name = "run"
        self.say(table.to_string())

        pk, en, th, rth = (
            runs[n]
            for n in (
                "H: aux_supply = pack",
                "H: engage_fraction = 0.3",
                "H: foc.coupling = thesis",
                "R: foc.coupling = thesis",
            )
        )
        fp = pk.frame
        bp = braking(fp, pk.metrics)
        self.gl("pk_t_stop", pk.metrics["t_stop_s"])
        self.gl("pk_T_aux", pk.metrics["torque_peak_braking_aux_nm"])
        self.gl("pk_i_peak", pk.metrics["i_batt_peak_charge_a"])
        self.gl("pk_i2_max", bp.i_batt2_A.max())
        self.gl("pk_v2_min", bp.v_batt2_V.min())
        self.gl("pk_v2_brake", float(bp.v_batt2_V.iloc[0]))
        self.gl("pk_dsoc2", float(bp.soc2_pct.iloc[-1] - bp.soc2_pct.iloc[0]))
        self.gl("pk_dsoc1", pk.metrics["soc_end_pct"] - pk.metrics["soc_start_pct"])
        fe = en.frame
        eng = braking(fe, en.metrics)
        eng = eng[eng.omega_e_aux_rad_s.notna()].iloc[0]
        self.gl("en_t_engage", eng.time_s)
        self.gl("en_w_engage", eng.omega_m_rad_s)
        self.gl("en_t_stop", en.metrics["t_stop_s"])
        self.gl("en_gain_ms", 1e3 * (mr["t_stop_s"] - en.metrics["t_stop_s"]))
        self.gl("en_E_aux_kj", en.metrics["energy_loss_aux_j"] / 1e3)
        self.gl("H_E_aux_kj", mh["energy_loss_aux_j"] / 1e3)
        self.gl("en_E_batt_kj", en.metrics["energy_to_battery_j"] / 1e3)
        self.gl("en_gain_pct", 100.0 * (mr["t_stop_s"] - en.metrics["t_stop_s"]) / gain)
        # Own pack: a little later; the main pack's peak charge current is regeneration's.
        self.check(
            0.0 < pk.metrics["t_stop_s"] - mh["t_stop_s"] < 0.1,
            '0.0 < pk.metrics["t_stop_s"] - mh["t_stop_s"] < 0.1',
        )
        self.check(
            abs(pk.metrics["i_batt_peak_charge_a"] / mr["i_batt_peak_charge_a"] - 1.0) < 0.01,
            'abs(pk.metrics["i_batt_peak_charge_a"] / mr["i_batt_peak_charge_a"] - 1.0) < 0.01',
        )
        # Late plugging: engaged above the guard speed (main motor at T_m), most of the time gain
        # for a fraction of the auxiliary motor's losses, and a larger torque peak than the default.
        self.check(
            eng.omega_m_rad_s > w_guard and abs(eng.T_e_main_Nm / T_max + 1.0) < 1e-3,
            "eng.omega_m_rad_s > w_guard and abs(eng.T_e_main_Nm / T_max + 1.0) < 1e-3",
        )
        self.check(
            mr["t_stop_s"] - en.metrics["t_stop_s"] > 0.5 * gain,
            'mr["t_stop_s"] - en.metrics["t_stop_s"] > 0.5 * gain',
        )
        self.check(
            en.metrics["energy_loss_aux_j"] < 0.5 * mh["energy_loss_aux_j"],
            'en.metrics["energy_loss_aux_j"] < 0.5 * mh["energy_loss_aux_j"]',
        )
        self.check(
            en.metrics["torque_peak_braking_nm"] < mh["torque_peak_braking_nm"],
            'en.metrics["torque_peak_braking_nm"] < mh["torque_peak_braking_nm"]',
        )
        # Thesis coupling: mechanics nearly unchanged; it creates more energy than the battery nets.
        self.check(
            abs(th.metrics["t_stop_s"] - mh["t_stop_s"]) < 0.02,
            'abs(th.metrics["t_stop_s"] - mh["t_stop_s"]) < 0.02',
        )
        self.check(
            th.metrics["energy_to_battery_j"] > mh["energy_kinetic_at_brake_j"],
            'th.metrics["energy_to_battery_j"] > mh["energy_kinetic_at_brake_j"]',
        )
        self.check(
            -th.metrics["energy_coupling_mismatch_braking_j"] > th.metrics["energy_to_battery_j"] > 0.0,
            '-th.metrics["energy_coupling_mismatch_braking_j"] > th.metrics["energy_to_battery_j"] > 0.0',
        )
        self.gl("th_H_i_peak", th.metrics["i_batt_peak_charge_a"])
        self.gl("th_R_i_peak", rth.metrics["i_batt_peak_charge_a"])
        self.gl("th_H_p_kw", th.metrics["p_batt_peak_charge_w"] / 1e3)
        self.gl("th_R_p_kw", rth.metrics["p_batt_peak_charge_w"] / 1e3)
        self.gl("th_H_vmax_brk", braking(th.frame, th.metrics).v_batt_V.max())
        self.gl("th_H_dsoc", th.metrics["soc_end_pct"] - th.metrics["soc_start_pct"])
        self.gl("th_R_dsoc", rth.metrics["soc_end_pct"] - rth.metrics["soc_start_pct"])
        self.gl("th_H_mis_kj", -th.metrics["energy_coupling_mismatch_braking_j"] / 1e3)
        self.gl("th_R_mis_kj", -rth.metrics["energy_coupling_mismatch_braking_j"] / 1e3)
        self.gl(
            "th_H_draw_kj",
            (-th.metrics["energy_coupling_mismatch_braking_j"] - th.metrics["energy_to_battery_j"]) / 1e3,
        )
        self.gl("en_T_peak", en.metrics["torque_peak_braking_nm"])
        self.gl("en_T_aux", en.metrics["torque_peak_braking_aux_nm"])
        self.gl("th_H_E_kj", th.metrics["energy_to_battery_j"] / 1e3)
        self.gl("th_H_t_stop", th.metrics["t_stop_s"])
        bth = braking(th.frame, th.metrics)
        k_min = bth.i_qs_main_A.idxmin()
        self.gl("th_iqs_main_min", bth.i_qs_main_A[k_min])
        self.gl("th_iqs_aux_at_min", bth.i_qs_aux_A[k_min])
        self.gl("th_iqs_aux_max", bth.i_qs_aux_A.max())
        self.gl("th_t_iqs_aux_max_ms", 1e3 * (bth.time_s[bth.i_qs_aux_A.idxmax()] - t_b))
        self.gl("th_t_iqs_main_min_ms", 1e3 * (bth.time_s[k_min] - t_b))
