"""Paper 003's fuzzy logic system (docs/papers.md §4.2, paper eq. 8-12): y = W^T S(Z).

Singleton fuzzifier, product inference, centre-average defuzzifier:
    S_l(Z) = prod_j mu_l(z_j) / sum_l prod_j mu_l(z_j),   mu_l(z) = exp(-(z - c_l)^2 / (2 w^2))
with one rule per centre c_l, the same index l for every input (diagonal rule base). S is
Lipschitz (the paper's Assumption 2.2), which its event-triggered proof needs.
"""

from __future__ import annotations

import numpy as np

DEFAULT_CENTRES = (-2.0, -1.0, 0.0, 1.0, 2.0)


def fuzzy_basis(z: np.ndarray, centres: np.ndarray | None = None, width: float = 1.0) -> np.ndarray:
    """S(Z) for inputs z (..., n_inputs): (..., n_rules), rows summing to 1."""
    z = np.asarray(z, float)
    centres = np.array(DEFAULT_CENTRES) if centres is None else centres
    d = z[..., None, :] - np.asarray(centres, float)[:, None]  # (..., rules, inputs)
    log_mu = -0.5 * np.sum(d * d, axis=-1) / (width * width)
    log_mu -= np.max(log_mu, axis=-1, keepdims=True)  # no underflow far out
    mu = np.exp(log_mu)
    return mu / np.sum(mu, axis=-1, keepdims=True)
