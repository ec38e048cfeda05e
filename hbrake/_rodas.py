"""Rodas5P, a linearly implicit (Rosenbrock–Wanner) solver for diffrax.

diffrax 0.7.2, the newest release, has no Rosenbrock method; its pull request #726
("Rosenbrock solvers", not merged) adds them. This module is that solver class for our
state vectors (one flat float64 array), written against diffrax's public solver interface,
so that diffrax keeps the step-size control, the events and the dense output. The
coefficients are Steinebach's Rodas5P (BIT Numer. Math. 63:27, 2023,
doi:10.1007/s10543-023-00967-x) in the Hairer–Wanner form (*Solving ODEs II*, §IV.7,
eq. 7.4), as transcribed in that pull request; ``tests/unit/test_rodas.py`` checks the
orders (5 for the step, 4 for the embedded solution, 4 for the dense output).

A step takes one Jacobian ``J = ∂f/∂y`` and one factorisation, of ``I/(hγ) − J`` (``γ`` the
diagonal coefficient), and solves for the eight transformed stages ``u = Γ k`` (Hairer–Wanner
eq. 7.25, which needs no product with ``J`` in the stages)

    (I/(hγ) − J) u_i = f(t₀ + α_i h, y₀ + Σ_j ã_ij u_j) + Σ_j c̃_ij u_j / h + h γ_i ∂f/∂t,

then ``y₁ = y₀ + Σ b̃_i u_i`` with the error estimate ``Σ (b̃_i − b̂̃_i) u_i``; the weights ``ã,
c̃, b̃`` come from the tableau's ``a, c, b`` through ``Γ⁻¹`` (:data:`T_A`, :data:`T_C`,
:data:`T_B`). The stages run in a ``lax.scan`` (measured on the hybrid drive: a step
48 µs against 85 µs written out stage by stage). An implicit Runge–Kutta method (Kvaerno5)
instead runs a Newton iteration at each of its stages.
"""

from __future__ import annotations

from typing import ClassVar

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
from jax.scipy.linalg import lu_factor, lu_solve

GAMMA = 0.21193756319429014
"""The diagonal coefficient γ."""

A = (
    (0.6358126895828704,),
    (0.31242290829798824, 0.0971569310417652),
    (1.3140825753299277, 1.8583084874257945, -2.1954603902496506),
    (0.42153145792835994, 0.25386966273009, -0.2365547905326239, -0.010005969169959593),
    (1.712028062121536, 2.4456320333807953, -3.117254839827603, -0.04680538266310614, 0.006400126988377645),
    (
        -0.9993030215739269,
        -1.5559156221686088,
        3.1251564324842267,
        0.24141811637172583,
        -0.023293468307707062,
        0.21193756319429014,
    ),
    (
        -0.003487250199264519,
        -0.1299669712056423,
        1.525941760806273,
        1.1496140949123888,
        -0.7043357115882416,
        -1.0497034859198033,
        0.21193756319429014,
    ),
)
"""``a_ij``, the stage values' weights (rows 2 … 8)."""

C = (
    (-0.6358126895828704,),
    (-0.4219499144476441, -0.12845036137023838),
    (0.38766328985840337, -2.0150665034868993, 3.2201109377224792),
    (3.165730533008969, 1.3574038770338352, -2.1414486119160854, -0.2677977215559399),
    (-2.711331083695463, -4.001547655549404, 6.24241127231183, 0.28822349903483196, -0.02969359529608471),
    (
        0.9958157713746624,
        1.4259486509629664,
        -1.5992146716779536,
        0.9081959785406629,
        -0.6810422432805345,
        -1.2616410491140935,
    ),
    (
        0.12584733011227164,
        0.1802058530898342,
        -0.20210253993991456,
        0.11477428094984177,
        -0.08606747399894099,
        0.08161021050037465,
        -0.42620522390775717,
    ),
)
"""``c_ij`` (the ``γ_ij`` of Hairer–Wanner), the Jacobian terms' weights (rows 2 … 8)."""

ALPHA = (0.0, 0.6358126895828704, 0.4095798393397535, 0.9769306725060716, 0.4288403609558664, 1.0, 1.0, 1.0)
"""``α_i``, the stages' times as fractions of the step."""

GAMMA_T = (
    0.21193756319429014,
    -0.42387512638858027,
    -0.3384627126235924,
    1.8046452872882734,
    2.325825639765069,
    0.0,
    0.0,
    0.0,
)
"""``γ_i``, the weights of the time derivative ∂f/∂t (the last three are zero: rounding
residues of order 1e-16 in the transcription dropped)."""

B = np.array(
    [
        0.12236007991300712,
        0.050238881884191906,
        1.3238392208663585,
        1.2643883758622305,
        -0.7904031855871826,
        -0.9680932754194287,
        -0.214267660713467,
        0.21193756319429014,
    ]
)
"""``b_i``, the solution's weights (order 5)."""

B_HAT = np.array([*A[-1], 0.0])
"""``b̂_i``, the embedded solution's weights (order 4; the stage value of stage 8)."""

DENSE = np.array(
    [
        B,
        [
            -0.8232744916805133,
            0.3181483349120214,
            0.16922330104086836,
            -0.049879453396320994,
            0.19831791977261218,
            0.31488148287699225,
            -0.16387506167704194,
            0.036457968151382296,
        ],
        [
            -0.6726085201965635,
            -1.3128972079520966,
            9.467244336394248,
            12.924520918142036,
            -9.002714541842755,
            -11.404611057341922,
            -1.4210850083209667,
            1.4221510811179898,
        ],
        [
            1.4025185206933914,
            0.9860299407499886,
            -11.006871867857507,
            -14.112585514422294,
            9.574969612795117,
            12.076626078349426,
            2.114222828697341,
            -1.0349095990054304,
        ],
    ]
)
"""The dense output's rows ``b, h₁, h₂, h₃``: ``y(t₀ + θh) = y₀ + θ Σ_i P_i(θ) k_i`` with
``P_i(θ) = (b_i − h₁ᵢ) + (h₁ᵢ − h₂ᵢ) θ + (h₂ᵢ − h₃ᵢ) θ² + h₃ᵢ θ³``."""

_POLY = np.vstack([DENSE[:-1] - DENSE[1:], DENSE[-1:]])
"""Coefficients of ``P_i(θ)`` by rising power of θ (powers × stages)."""


def _lower(rows) -> np.ndarray:
    out = np.zeros((len(rows) + 1, len(rows) + 1))
    for i, row in enumerate(rows):
        out[i + 1, : i + 1] = row
    return out


_GAMMA_INV = np.linalg.inv(_lower(C) + GAMMA * np.eye(len(ALPHA)))
"""``Γ⁻¹``, with ``Γ`` the lower-triangular matrix of ``c_ij`` and ``γ`` on its diagonal."""
T_A = _lower(A) @ _GAMMA_INV
"""Stage-value weights on the transformed stages ``u = Γ k`` (Hairer–Wanner eq. 7.25)."""
T_C = -np.tril(_GAMMA_INV, -1)
"""Weights of the earlier transformed stages in a stage's right-hand side (divided by h)."""
T_B, T_B_HAT, T_POLY = B @ _GAMMA_INV, B_HAT @ _GAMMA_INV, _POLY @ _GAMMA_INV
"""The solution's, the embedded solution's and the dense output's weights on ``u``."""


class RodasInterpolation(diffrax.AbstractLocalInterpolation):
    """The dense output of one Rodas5P step."""

    t0: float  # type: ignore[misc]  # a field here, as in diffrax's own interpolations
    t1: float  # type: ignore[misc]
    y0: jax.Array
    u: jax.Array
    """The transformed stages (stages × states)."""

    def evaluate(self, t0, t1=None, left: bool = True):
        """The state at ``t0`` (or its increment from ``t0`` to ``t1``)."""
        del left
        if t1 is not None:
            return self.evaluate(t1) - self.evaluate(t0)
        theta = (t0 - self.t0) / (self.t1 - self.t0)
        powers = theta ** jnp.arange(_POLY.shape[0])
        weights = theta * (jnp.asarray(T_POLY).T @ powers)
        return self.y0 + weights @ self.u


class Rodas5P(diffrax.AbstractAdaptiveSolver):
    """Steinebach's Rodas5P: order 5, stiffly accurate, L-stable, eight stages; the state
    must be one 1-D array (our drives' state vector)."""

    term_structure: ClassVar = diffrax.AbstractTerm
    interpolation_cls: ClassVar = RodasInterpolation

    def order(self, terms) -> int:
        """Order of the solution."""
        return 5

    def init(self, terms, t0, t1, y0, args) -> None:
        """No state is carried from step to step."""
        return None

    def step(self, terms, t0, t1, y0, args, solver_state, made_jump):
        """One step from ``t0`` to ``t1``: ``(y1, error, dense info, None, result)``."""
        del solver_state, made_jump
        h = t1 - t0

        def f(t, y):
            return terms.vf(t, y, args)

        f0, f_t = jax.jvp(lambda t: f(t, y0), (t0,), (jnp.ones_like(t0),))
        J = jax.jacfwd(lambda y: f(t0, y))(y0)
        eye = jnp.eye(y0.size, dtype=y0.dtype)
        W = lu_solve(lu_factor(eye / (h * GAMMA) - J), eye)
        u0 = W @ (f0 + (h * GAMMA_T[0]) * f_t)

        def stage(u, i):
            y_i = y0 + jnp.asarray(T_A)[i] @ u
            rate = f(t0 + jnp.asarray(ALPHA)[i] * h, y_i)
            rhs = rate + (jnp.asarray(T_C)[i] @ u) / h + (h * jnp.asarray(GAMMA_T)[i]) * f_t
            return u.at[i].set(W @ rhs), None

        u = jnp.zeros((len(ALPHA), y0.size), y0.dtype).at[0].set(u0)
        u, _ = jax.lax.scan(stage, u, jnp.arange(1, len(ALPHA)))
        y1 = y0 + jnp.asarray(T_B) @ u
        error = jnp.asarray(T_B - T_B_HAT) @ u
        return y1, error, dict(y0=y0, u=u), None, diffrax.RESULTS.successful

    def func(self, terms, t0, y0, args):
        """The vector field at ``(t0, y0)``."""
        return terms.vf(t0, y0, args)
