"""Artificial potential functions U(ỹ) for the ATJCM (paper §II.2.1, eqs. 12-14).

The transpose-Jacobian law τ = Jᵀ ∇U(ỹ) − K_v q̇ + g(q) (eq. 12) works with any potential
that is positive definite with its minimum at ỹ = 0; the paper proposes eq. (13) and says
others may be used. A potential here is any object with

    value(y_err)    -> float          U(ỹ)
    gradient(y_err) -> ndarray (n,)   ∇U(ỹ)

Both built-ins are sums of one term per task coordinate. Their gains are validated where
the scenario is loaded (AtjcmConfig.validate); the constructors trust them.
"""

import typing

import numpy as np

from tjhic_drake import kernels


class PotentialFunction(typing.Protocol):
    """What the ATJCM needs of a potential: U(ỹ) and ∇U(ỹ)."""

    def value(self, y_err: np.ndarray) -> float: ...

    def gradient(self, y_err: np.ndarray) -> np.ndarray: ...



class PaperPotential:
    """The paper's potential, eq. (13), and its gradient, eq. (14):

        U(ỹ) = Σᵢ K_pi [ (2/σᵢ)(log(1 + e^{σᵢ ỹᵢ}) − log 2) − ỹᵢ ]
             = Σᵢ (2 K_pi / σᵢ) log cosh(σᵢ ỹᵢ / 2)
        ∂U/∂ỹᵢ = K_pi (1 − e^{−σᵢ ỹᵢ}) / (1 + e^{−σᵢ ỹᵢ}) = K_pi tanh(σᵢ ỹᵢ / 2)

    U(0) = 0 and U > 0 elsewhere; each gradient term is a saturating spring bounded by K_pi
    (N, or N·m for orientation rows), with small-error stiffness K_pi σᵢ / 2.
    """

    def __init__(self, K_p, sigma):
        self.K_p = np.asarray(K_p, dtype=float)
        self.sigma = np.asarray(sigma, dtype=float)
        assert self.K_p.shape == self.sigma.shape
        self._half_sigma = 0.5 * self.sigma
        self._scale = 2.0 * self.K_p / self.sigma

    def value(self, y_err: np.ndarray) -> float:
        x = np.abs(self._half_sigma * y_err)
        log_cosh = x + np.log1p(np.exp(-2.0 * x)) - np.log(2.0)  # overflow-free
        return float(self._scale @ log_cosh)

    def gradient(self, y_err: np.ndarray) -> np.ndarray:
        # eq. (14), compiled: it runs every control tick
        return kernels.saturating_spring(self.K_p, self._half_sigma,
                                         np.asarray(y_err, dtype=float),
                                         np.empty(self.K_p.size))


class QuadraticPotential:
    """U(ỹ) = ½ Σᵢ k_i ỹᵢ², ∇U = k ⊙ ỹ: the classic transpose-Jacobian PD regulator
    (Miyazaki and Arimoto 1985). Unbounded; k (N/m, N·m/rad) is the stiffness."""

    def __init__(self, stiffness):
        self.stiffness = np.asarray(stiffness, dtype=float)

    def value(self, y_err: np.ndarray) -> float:
        return float(0.5 * self.stiffness @ (y_err * y_err))

    def gradient(self, y_err: np.ndarray) -> np.ndarray:
        return self.stiffness * y_err
