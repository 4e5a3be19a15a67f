# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The control law of Sec. III, piece by piece, against values computed by hand."""
import math

import numpy as np
import pytest

from pm_joint_ros.core.control_law import (PRESETS, ControlLaw, Gains, Law, LawLimits,
                                           NetworkStructure, OracleInverse)
from pm_joint_ros.core.deadzone import DeadZone
from pm_joint_ros.core.network import sigmoid
from pm_joint_ros.core.reference import ReferenceSample

# y = (0.5, -0.2), theta_d = 0.3, theta_d' = 0.1, theta_d'' = -0.4, k = 8, K_r = 10:
# e1 = 0.2, e2 = -0.3, r = 8 * 0.2 - 0.3 = 1.3, Y_d = 0.4 + 8 * (-0.3) = -2.0
Y1, Y2 = 0.5, -0.2
REF = ReferenceSample(0.3, 0.1, -0.4)
DT = 1e-3


# The matrix forms of Sec. II-C, as the reference the in-place control step is checked against.
def activation(z: np.ndarray) -> np.ndarray:
    """Psi(z): the hidden activations followed by the bias unit 1, length n + 1."""
    return np.append(sigmoid(z), 1.0)


def activation_jacobian(z: np.ndarray) -> np.ndarray:
    """Psi'(z): the (n + 1) x n Jacobian, diag(sigma (1 - sigma)) over a zero row for the bias."""
    s = sigmoid(z)
    return np.vstack([np.diag(s * (1.0 - s)), np.zeros((1, z.size))])


def sigma(z):
    return 1.0 / (1.0 + math.exp(-z))


def small(law=Law.ADAPTIVE_NN, gains=PRESETS['default']):
    """n = 1, m = 1 with the paper's constant weights: W = 0.1, V = -0.1."""
    return ControlLaw(gains, NetworkStructure(hidden_dynamics=1, hidden_compensator=1), law)


def test_filtered_error_and_yd():
    out = small().step(Y1, Y2, REF, DT)
    assert out.e1 == pytest.approx(0.2) and out.e2 == pytest.approx(-0.3)
    assert out.r == pytest.approx(1.3)                                     # (7)
    # with PD, u = -Y_d - K_r r = 2.0 - 13.0                                 (8)
    assert small(Law.PD).step(Y1, Y2, REF, DT).u == pytest.approx(-11.0)


def test_nn1_output_and_u_dc():
    out = small().step(Y1, Y2, REF, DT)
    s_a = sigma(0.1 * (0.5 - 0.2 + 1.0))                  # W_a^T Y1 = 0.13, sigma = 0.532454
    assert out.g_hat == pytest.approx(-0.1 * (s_a + 1.0))                  # -0.1532454
    assert out.u_dc == pytest.approx(0.1 * (s_a + 1.0) + 2.0 - 13.0)       # (13): -10.8467546


def nn2_by_hand(u_dc, r=1.3, alpha=0.1, xi=0.01):
    """Y2, z, sigma, u_dl and p for m = 1 and the initial weights W_b = 0.1, V_b = -0.1."""
    norm_wb, norm_vb = math.sqrt(5 * 0.01), math.sqrt(2 * 0.01)
    y2 = [u_dc, r / alpha, xi, norm_wb + norm_vb, 1.0]
    z = 0.1 * sum(y2)
    s = sigma(z)
    norm_y2 = math.sqrt(sum(x * x for x in y2))
    p = 1 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2                # (20)
    return y2, z, s, -0.1 * (s + 1.0), p


def test_nn2_output_robust_term_and_u():
    c = small()
    c.zeta = 0.7
    out = c.step(Y1, Y2, REF, DT)
    _, _, _, u_dl, p = nn2_by_hand(out.u_dc)
    assert out.u_dl == pytest.approx(u_dl)                                 # (16)
    assert out.u_dr == pytest.approx(-0.7 * p * math.tanh(1.3 * p / 0.1))  # (22)
    assert out.u == pytest.approx(out.u_dc - u_dl + out.u_dr)              # (10)


def test_the_reference_activation_appends_the_bias_unit_and_its_jacobian_a_zero_row():
    z = np.array([0.0, math.log(3.0)])
    assert activation(z) == pytest.approx([0.5, 0.75, 1.0])
    assert activation_jacobian(z) == pytest.approx(
        np.array([[0.25, 0.0], [0.0, 0.1875], [0.0, 0.0]]))


def test_one_step_of_each_weight_law():
    g = PRESETS['default']
    c = small()
    c.zeta = 0.7
    out = c.step(Y1, Y2, REF, DT)
    r = 1.3
    s_a = sigma(0.13)
    # (14): V_a += dt gamma_Va (r Psi_a - I_Va V_a)
    assert c.v_a == pytest.approx([-0.1 + DT * g.rate_va * (r * s_a + g.leak_va * 0.1),
                                   -0.1 + DT * g.rate_va * (r * 1.0 + g.leak_va * 0.1)])
    y2, z, s, _, p = nn2_by_hand(out.u_dc)
    ds = s * (1 - s)
    # (17): V_b += dt gamma_Vb (r (Psi_b - Psi_b' W_b^T Y2) - I_Vb V_b)
    assert c.v_b == pytest.approx([-0.1 + DT * g.rate_vb * (r * (s - ds * z) + g.leak_vb * 0.1),
                                   -0.1 + DT * g.rate_vb * (r * 1.0 + g.leak_vb * 0.1)])
    # (18): W_b += dt gamma_Wb (r Y2 V_b^T Psi_b' - I_Wb W_b), V_b^T Psi_b' = -0.1 ds
    expected_wb = [0.1 + DT * g.rate_wb * (r * yi * (-0.1 * ds) - g.leak_wb * 0.1) for yi in y2]
    assert c.w_b[:, 0] == pytest.approx(expected_wb)
    # (23): zeta += dt gamma_zeta (r p tanh(r p / alpha) - I_zeta zeta)
    assert c.zeta == pytest.approx(0.7 + DT * g.rate_zeta * (
        r * p * math.tanh(r * p / 0.1) - g.leak_zeta * 0.7))


def test_shapes_of_every_array_with_the_papers_sizes():
    c = ControlLaw()
    c.step(Y1, Y2, REF, DT)
    assert c.w_a.shape == (3, 11) and c.v_a.shape == (12,)
    assert c.w_b.shape == (5, 21) and c.v_b.shape == (22,)


def test_the_input_weights_of_nn1_never_adapt():
    c = ControlLaw()
    before = c.w_a.copy()
    for _ in range(10):
        c.step(Y1, Y2, REF, DT)
    assert np.array_equal(c.w_a, before)


def test_without_compensator_u_dl_is_zero_and_nn2_is_held():
    c = small(Law.NN_NO_COMPENSATOR)
    out = c.step(Y1, Y2, REF, DT)
    assert out.u_dl == 0.0
    assert c.v_b == pytest.approx([-0.1, -0.1]) and c.w_b == pytest.approx(np.full((5, 1), 0.1))
    # the held NN2 weights still enter p, so the robust term equals the full law's
    _, _, _, _, p = nn2_by_hand(out.u_dc)
    assert c.zeta == pytest.approx(DT * 0.1 * 1.3 * p * math.tanh(1.3 * p / 0.1))


def test_paper_preset_is_sec_iv_as_printed():
    paper = PRESETS['paper']
    assert (paper.k, paper.feedback_gain, paper.alpha, paper.xi) == (8.0, 10.0, 0.01, 0.01)
    assert (paper.leak_va, paper.leak_vb, paper.leak_wb, paper.leak_zeta) == (
        0.005, -0.005, -0.005, 0.05)
    assert (paper.rate_va, paper.rate_vb, paper.rate_wb, paper.rate_zeta) == (0.9, 0.9, 0.3, 0.1)


def test_default_preset_differs_from_the_paper_only_in_alpha_and_leakages():
    assert PRESETS['default'] == Gains(**{**PRESETS['paper'].__dict__, 'alpha': 0.1,
                                          'leak_vb': 0.005, 'leak_wb': 0.005})


def test_constant_initialization_makes_all_hidden_units_identical():
    c = ControlLaw()
    for _ in range(100):
        c.step(Y1, Y2, REF, DT)
    assert np.allclose(c.w_b, c.w_b[:, :1]) and np.allclose(c.v_b[:-1], c.v_b[0])


def test_random_initialization_is_seeded_and_breaks_symmetry():
    structure = NetworkStructure(initialization='random', seed=7, initial_input_weight=0.5)
    first, again = ControlLaw(structure=structure), ControlLaw(structure=structure)
    assert np.array_equal(first.w_b, again.w_b)
    assert np.unique(first.w_b[0]).size == 21 and np.max(np.abs(first.w_b)) <= 0.5


def test_reset_restores_the_initial_weights():
    c = ControlLaw()
    for _ in range(10):
        c.step(Y1, Y2, REF, DT)
    c.reset()
    assert c.zeta == 0.0 and np.all(c.v_a == -0.1) and np.all(c.w_b == 0.1)


def test_oracle_sends_the_exact_inverse_of_the_true_dead_zone():
    dz = DeadZone(-3.0, 4.0)
    oracle = OracleInverse(dz, structure=NetworkStructure(hidden_dynamics=1, hidden_compensator=1))
    desired = small(Law.NN_NO_COMPENSATOR).step(Y1, Y2, REF, DT).u
    out = oracle.step(Y1, Y2, REF, DT)
    assert dz.output(out.u) == pytest.approx(desired)


def test_the_in_place_update_equals_the_matrix_form_of_17_and_18():
    structure = NetworkStructure(initialization='random', seed=3, initial_input_weight=0.8)
    c = ControlLaw(structure=structure)
    c.v_b = np.random.default_rng(4).uniform(-1, 1, 22)
    c.zeta = 0.3
    g = c.gains
    v_b, w_b = c.v_b.copy(), c.w_b.copy()
    out = c.step(Y1, Y2, REF, DT)
    y2 = np.array([out.u_dc, out.r / g.alpha, g.xi, np.linalg.norm(w_b) + np.linalg.norm(v_b),
                   1.0])
    z = w_b.T @ y2
    psi, jac = activation(z), activation_jacobian(z)
    assert out.u_dl == pytest.approx(v_b @ psi)                                     # (16)
    v_dot = g.rate_vb * out.r * (psi - jac @ w_b.T @ y2) - g.rate_vb * g.leak_vb * v_b    # (17)
    w_dot = g.rate_wb * out.r * np.outer(y2, v_b @ jac) - g.rate_wb * g.leak_wb * w_b     # (18)
    assert c.v_b == pytest.approx(v_b + DT * v_dot, rel=1e-12, abs=1e-15)
    assert c.w_b == pytest.approx(w_b + DT * w_dot, rel=1e-12, abs=1e-15)


def va_norms(limits: LawLimits, steps: int = 200):
    """||V_a|| after each step on a joint held 0.3 rad off a reference moving away."""
    law = ControlLaw(Gains(leak_va=0.0), limits=limits)
    norms = []
    for k in range(steps):
        law.step(0.6, 0.0, ReferenceSample(0.3, 0.1 + 1e-3 * k, 0.0), DT)
        norms.append(float(np.linalg.norm(law.v_a)))
    return np.array(norms)


def test_the_projection_holds_norm_va_on_its_ball_and_0_is_the_paper_law():
    free, bounded = va_norms(LawLimits()), va_norms(LawLimits(va_max=0.3))
    assert free[-1] > 0.45                          # from 0.1 sqrt(12) = 0.346, outward
    assert bounded.max() <= 0.3 * (1 + 1e-12) and bounded[-1] == pytest.approx(0.3, rel=1e-12)
    assert np.array_equal(va_norms(LawLimits(va_max=0.0)), free)
