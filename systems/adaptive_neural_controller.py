"""Robust adaptive neural-network controller, RANNC (seed 000, Eqs. 21–28).

    e   = x_E − x_Ed,   ẋ_r = ẋ_Ed − Λ e,   r = ẋ_E − ẋ_r
    τ   = (S̄ᵀB)⁻¹ J_Eᵀ [ ĥ_NN − K_I ∫r dt − K_P r − K sgn(r) ]

ĥ_NN has one component per extended-task coordinate, each a 3-layer MISO
network f_k = Σ_j tanh(Σ_i x_i w_ihkji + θ_hkj) w_hokj + θ_ok on the inputs
x_in = [ζ, q̇, x_Ed, ẋ_Ed, ẍ_Ed]. Every weight and threshold θ adapts by
Eq. 28, θ̇ = −Γ_θ r_k ∂ĥ_k/∂θ, advanced by explicit Euler at the control rate.
The K networks are one batched computation: weights are stacked arrays
W_ih (K, N_h, N_in), θ_h (K, N_h), w_ho (K, N_h), θ_o (K,).
"""

from dataclasses import dataclass

import numpy as np
from numba import njit
from pydrake.systems.framework import BasicVector, LeafSystem


@dataclass
class NetworkWeights:
    """Weights of K MISO networks with N_h hidden units and N_in inputs."""

    W_ih: np.ndarray  # (K, N_h, N_in) input → hidden
    theta_h: np.ndarray  # (K, N_h) hidden thresholds
    w_ho: np.ndarray  # (K, N_h) hidden → output
    theta_o: np.ndarray  # (K,) output thresholds

    @staticmethod
    def random(num_networks, num_hidden, num_inputs, scale, seed):
        """Small random weights from a seeded generator (zero weights never adapt:
        ∂f/∂W_ih = w_ho (1 − h²) x vanishes with w_ho)."""
        rng = np.random.default_rng(seed)
        return NetworkWeights(
            rng.uniform(-scale, scale, (num_networks, num_hidden, num_inputs)),
            rng.uniform(-scale, scale, (num_networks, num_hidden)),
            rng.uniform(-scale, scale, (num_networks, num_hidden)),
            np.zeros(num_networks))

    def flat(self):
        return np.concatenate([self.W_ih.ravel(), self.theta_h.ravel(), self.w_ho.ravel(),
                               self.theta_o])

    @staticmethod
    def from_flat(vector, num_networks, num_hidden, num_inputs):
        K, H, I = num_networks, num_hidden, num_inputs
        a, b = K * H * I, K * H * (I + 1)
        return NetworkWeights(vector[:a].reshape(K, H, I), vector[a:b].reshape(K, H),
                              vector[b:b + K * H].reshape(K, H), vector[b + K * H:])


def network_forward(weights, x):
    """ĥ (K,) and the hidden activations h = tanh(W_ih x + θ_h) (K, N_h)."""
    hidden = np.tanh(weights.W_ih @ x + weights.theta_h)
    return (hidden * weights.w_ho).sum(axis=1) + weights.theta_o, hidden


def adapt_weights(weights, hidden, x, r, gamma, h):
    """One explicit-Euler step of Eq. 28, θ ← θ − h Γ r_k ∂ĥ_k/∂θ, in place.

    ∂f_k/∂θ_o = 1, ∂f_k/∂w_ho,j = h_j, ∂f_k/∂θ_h,j = w_ho,j (1 − h_j²),
    ∂f_k/∂W_ih,ji = w_ho,j (1 − h_j²) x_i, all at the weights before the step.
    `gamma` is Γ (one gain for all weights).
    """
    _adapt(weights.W_ih, weights.theta_h, weights.w_ho, weights.theta_o, hidden, x,
           h * gamma * r)


# A single compiled pass over the K·N_h·N_in weights (28 000 for the paper's
# networks); numpy needs a temporary of that size and three passes.
@njit(cache=True)
def _adapt(W_ih, theta_h, w_ho, theta_o, hidden, x, step):
    K, H, I = W_ih.shape
    for k in range(K):
        theta_o[k] -= step[k]
        for j in range(H):
            back = step[k] * w_ho[k, j] * (1.0 - hidden[k, j] * hidden[k, j])
            w_ho[k, j] -= step[k] * hidden[k, j]
            theta_h[k, j] -= back
            for i in range(I):
                W_ih[k, j, i] -= back * x[i]


def robust_term(r, boundary_layer):
    """sgn(r) as in the paper (boundary_layer = 0), or the saturation r/φ
    clipped to ±1 within a boundary layer φ > 0."""
    if boundary_layer > 0.0:
        return np.clip(r / boundary_layer, -1.0, 1.0)
    return np.sign(r)


def rannc_task_force(h_nn, r, integral_r, K_P, K_I, K_robust, boundary_layer):
    """The bracket of Eq. 21: ĥ_NN − K_I ∫r − K_P r − K sgn(r) (diagonal gains)."""
    return h_nn - K_I * integral_r - K_P * r - K_robust * robust_term(r, boundary_layer)


class AdaptiveNeuralController(LeafSystem):
    """RANNC, discrete at the control period; network weights and ∫r are
    discrete state.

    Args:
        num_positions: nζ (the network sees all positions ζ).
        reduced_speed_indices: indices of the independent speeds q̇ in the plant's
            velocity vector (ζ̇).
        num_hidden: N_h of each network.
        Lambda, K_P, K_I, K_robust: diagonal gains (n,) of Eqs. 21–23.
        gamma: Γ of Eq. 28 (every weight and threshold).
        weight_scale, seed: initial weights uniform in ±scale from this seed.
        control_period: h (s).
        input_matrix_inverse: (S̄ᵀB)⁻¹ (n, n); identity by default.
        boundary_layer: φ of the sgn term (0: sgn as in the paper).
        adapt: False freezes the weights (Eq. 28 switched off).

    .. pydrake_system::

        name: AdaptiveNeuralController
        input_ports:
        - plant_state
        - x_E
        - xdot_E
        - x_Ed
        - xdot_Ed
        - xddot_Ed
        - J_E
        output_ports:
        - actuation
        - network_output
        - filtered_error
    """

    def __init__(self, num_positions, reduced_speed_indices, num_hidden, Lambda, K_P, K_I,
                 K_robust, gamma, weight_scale, seed, control_period,
                 input_matrix_inverse=None, boundary_layer=0.0, adapt=True):
        super().__init__()
        n = len(Lambda)
        self._n = n
        self._nq = num_positions
        self._speeds = np.asarray(reduced_speed_indices, dtype=int)
        num_inputs = num_positions + len(self._speeds) + 3 * n
        self._shape = (n, num_hidden, num_inputs)
        self._Lambda, self._K_P, self._K_I, self._K = (np.asarray(g, float) for g in
                                                       (Lambda, K_P, K_I, K_robust))
        self._gamma = float(gamma)
        self._h = control_period
        # (S̄ᵀB)⁻¹; None is the identity (the reference robot), skipped in the step.
        self._B_inv = None if input_matrix_inverse is None else np.asarray(
            input_matrix_inverse, float)
        self._boundary_layer = float(boundary_layer)
        self._adapt = adapt

        # [ζ; ζ̇]: the mobile plant has as many velocities as positions.
        self._state_port = self.DeclareVectorInputPort("plant_state", 2 * num_positions)
        self._task_ports = [self.DeclareVectorInputPort(name, n) for name in
                            ("x_E", "xdot_E", "x_Ed", "xdot_Ed", "xddot_Ed")]
        self._J_E_port = self.DeclareVectorInputPort("J_E", n * n)

        initial = NetworkWeights.random(n, num_hidden, num_inputs, weight_scale, seed)
        self._weights_index = self.DeclareDiscreteState(BasicVector(initial.flat()))
        self._integral_index = self.DeclareDiscreteState(n)
        self._tau_index = self.DeclareDiscreteState(n)
        self._h_index = self.DeclareDiscreteState(n)
        self._r_index = self.DeclareDiscreteState(n)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.DeclareStateOutputPort("actuation", self._tau_index)
        self.DeclareStateOutputPort("network_output", self._h_index)
        self.DeclareStateOutputPort("filtered_error", self._r_index)

    def _initialize(self, context, discrete_state):
        self._update(context, discrete_state, step=0.0)

    def _update(self, context, discrete_state, step=None):
        h = self._h if step is None else step
        state = self._state_port.Eval(context)
        zeta = state[:self._nq]
        qd = state[self._nq:][self._speeds]
        x_E, xd_E, x_Ed, xd_Ed, xdd_Ed = (p.Eval(context) for p in self._task_ports)
        J_E = self._J_E_port.Eval(context).reshape(self._n, self._n)

        r = xd_E - (xd_Ed - self._Lambda * (x_E - x_Ed))
        x_in = np.concatenate([zeta, qd, x_Ed, xd_Ed, xdd_Ed])
        # discrete_state starts as a copy of the current state: update the
        # weights in place (views into it), without copying 30 000 numbers.
        weights = NetworkWeights.from_flat(
            discrete_state.get_mutable_value(self._weights_index), *self._shape)
        h_nn, hidden = network_forward(weights, x_in)
        integral = context.get_discrete_state(self._integral_index).value()
        force = rannc_task_force(h_nn, r, integral, self._K_P, self._K_I, self._K,
                                 self._boundary_layer)
        tau = force @ J_E  # J_Eᵀ F
        if self._B_inv is not None:
            tau = self._B_inv @ tau
        if self._adapt and h > 0.0:
            adapt_weights(weights, hidden, x_in, r, self._gamma, h)
        discrete_state.set_value(self._integral_index, integral + h * r)
        discrete_state.set_value(self._tau_index, tau)
        discrete_state.set_value(self._h_index, h_nn)
        discrete_state.set_value(self._r_index, r)
