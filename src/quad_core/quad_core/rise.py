"""Paper 000's fuzzy-tuned RISE law, shared by its height (outer) and attitude (inner) channels.

Per channel, with e1 = x - x_d (docs/papers.md §1.2, paper eq. 6-7 and 14):
    e2 = e1' + a1 e1,    r = e2' + a2 e2
    mu' = -(k + 1) r - beta sgn(e2)           (mu := g0(x) u, the input the channel feels)
integrated so that no acceleration is needed, with the fuzzy, time-varying k:
    mu = mu(0) - (k + 1) e2 + (k(0) + 1) e2(0) + nu
    nu' = k' e2 - (k + 1) a2 e2 - beta sgn(e2)
and anti-windup: nu is frozen on a row whose channel is saturated when nu' would push further
into the saturation (docs/papers.md §1.2: without it the height channel winds up on 0 N / 125 N).

The gain tuner is paper 000's 3 x 3 rule table (Table 1, docs/papers.md §1.3) on the normalised error
and its derivative: triangles N, Z, P, product inference, weighted average of singletons.
Output 1 is k, output 2 is beta. ``literal`` reads the table as printed (negative errors give
small gains); ``symmetric`` feeds it |e| and |e'| mapped onto [-1, 1], so N/Z/P become
zero/small/large.

Defaults (the paper's values are lost; docs/papers.md §1.3-1.4 proposes alpha1 = alpha2 = 3 and
k = 5/10/20): alpha1 = 3, alpha2 = 5, k = 10/20/40, beta = 0.5/1/2. Measured on our plant from
the ground start with the paper's noise, docs/papers.md's set settles z in 2.3-2.4 s; this set in
1.7 s, every output under 2 s (3 s with Delta g). A larger alpha1 is not the way: the
deceleration of the 6 m climb is limited by gravity (thrust >= 0), and the overshoot grows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import param

# Rows: error N, Z, P; columns: error rate N, Z, P. 0 = small, 1 = medium, 2 = big.
RULES_K = np.array([[0, 0, 1], [0, 1, 2], [1, 2, 2]])
RULES_BETA = np.array([[0, 1, 1], [1, 1, 1], [1, 1, 2]])
TUNER_READINGS = ('literal', 'symmetric')


def triangles(x: np.ndarray) -> np.ndarray:
    """Memberships N = (-1, -1, 0), Z = (-1, 0, 1), P = (0, 1, 1) of x in [-1, 1]; (..., 3)."""
    x = np.clip(x, -1.0, 1.0)
    return np.stack([np.clip(-x, 0.0, 1.0), 1.0 - np.abs(x), np.clip(x, 0.0, 1.0)], axis=-1)


def fuzzy_gains(
    e: np.ndarray, e_dot: np.ndarray, k_levels: np.ndarray, beta_levels: np.ndarray, reading: str = 'literal'
) -> tuple[np.ndarray, np.ndarray]:
    """(k, beta) per element of the normalised error e and rate e_dot (Table 1 of paper 000).

    k_levels, beta_levels: the singletons (small, medium, big), broadcast against e."""
    if reading == 'symmetric':
        e, e_dot = 2.0 * np.abs(e) - 1.0, 2.0 * np.abs(e_dot) - 1.0
    me, md = triangles(e), triangles(e_dot)
    w = me[..., :, None] * md[..., None, :]  # (..., 3, 3); the memberships sum to 1
    k_levels, beta_levels = np.asarray(k_levels, float), np.asarray(beta_levels, float)
    k = np.zeros(np.shape(e))
    beta = np.zeros(np.shape(e))
    for level in range(3):
        k = k + np.sum(w * (level == RULES_K), axis=(-2, -1)) * k_levels[..., level]
        beta = beta + np.sum(w * (level == RULES_BETA), axis=(-2, -1)) * beta_levels[..., level]
    return k, beta


@dataclass
class RiseParams:
    """The parameters every RISE channel set shares (the height and attitude nodes add their
    limits, and their own units in the scales)."""

    alpha1: float = param(3.0, 'error gain alpha1 of e2 = e1_dot + alpha1 e1, every channel (1/s)', 1e-3, 1e3)
    alpha2: float = param(5.0, 'error gain alpha2 of r = e2_dot + alpha2 e2, every channel (1/s)', 1e-3, 1e3)
    k_levels: tuple = param((10.0, 20.0, 40.0), 'fuzzy singletons small/medium/big of k (1/s)', 0.0, 1e4)
    beta_levels: tuple = param((0.5, 1.0, 2.0), 'fuzzy singletons small/medium/big of beta (unit of e/s^3)', 0.0, 1e4)
    error_scale: float = param(1.0, 'error normalising the tuner input (unit of e)', 1e-6, 1e3)
    rate_scale: float = param(1.0, 'error rate normalising the tuner input (unit of e/s)', 1e-6, 1e3)
    tuner_reading: str = param('literal', 'rule table as printed, or on |e| and |e_dot|', choices=TUNER_READINGS)


class RiseChannels:
    """n RISE channels for a batch of B rows; every operation is per channel (diagonal).

    alpha1, alpha2, scale_e, scale_rate: (n,); k_levels, beta_levels: (n, 3)."""

    def __init__(
        self,
        alpha1: np.ndarray,
        alpha2: np.ndarray,
        scale_e: np.ndarray,
        scale_rate: np.ndarray,
        k_levels: np.ndarray,
        beta_levels: np.ndarray,
        period: float,
        reading: str = 'literal',
    ) -> None:
        if reading not in TUNER_READINGS:
            raise ValueError(f'tuner reading must be one of {TUNER_READINGS}, got {reading!r}')
        self.a1, self.a2 = np.asarray(alpha1, float), np.asarray(alpha2, float)
        self.scale_e, self.scale_rate = np.asarray(scale_e, float), np.asarray(scale_rate, float)
        self.k_levels, self.beta_levels = np.asarray(k_levels, float), np.asarray(beta_levels, float)
        self.period = period
        self.reading = reading

    @classmethod
    def from_params(cls, p: RiseParams, channels: int, period: float) -> RiseChannels:
        """channels channels with the same parameters."""
        return cls(
            np.full(channels, p.alpha1),
            np.full(channels, p.alpha2),
            np.full(channels, p.error_scale),
            np.full(channels, p.rate_scale),
            np.tile(p.k_levels, (channels, 1)),
            np.tile(p.beta_levels, (channels, 1)),
            period,
            p.tuner_reading,
        )

    def retune(self, p: RiseParams) -> None:
        """The gains and scales of p for every channel from the next sample on; the integral
        state (nu, offset) is kept."""
        fresh = RiseChannels.from_params(p, len(self.a1), self.period)
        for name in ('a1', 'a2', 'scale_e', 'scale_rate', 'k_levels', 'beta_levels', 'reading'):
            setattr(self, name, getattr(fresh, name))

    def gains(self, e1: np.ndarray, e1_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return fuzzy_gains(e1 / self.scale_e, e1_dot / self.scale_rate, self.k_levels, self.beta_levels, self.reading)

    def reset(self, e1: np.ndarray, e1_dot: np.ndarray, mu0: np.ndarray) -> None:
        """Start with mu = mu0 (B, n) at the given errors."""
        self.k, _ = self.gains(e1, e1_dot)
        self.e2_0 = e1_dot + self.a1 * e1
        self.offset = np.asarray(mu0, float) + (self.k + 1.0) * self.e2_0
        self.nu = np.zeros_like(self.offset)

    def update(self, e1: np.ndarray, e1_dot: np.ndarray) -> np.ndarray:
        """mu (B, n) at this sample; call ``saturated`` afterwards to advance nu."""
        k_prev = self.k
        self.k, self.beta = self.gains(e1, e1_dot)
        self.e2 = e1_dot + self.a1 * e1
        k_rate = (self.k - k_prev) / self.period
        self.nu_rate = k_rate * self.e2 - (self.k + 1.0) * self.a2 * self.e2 - self.beta * np.sign(self.e2)
        return self.offset - (self.k + 1.0) * self.e2 + self.nu

    def saturated(self, high: np.ndarray, low: np.ndarray) -> None:
        """Advance nu one period, frozen where the channel is at its high (low) limit and nu'
        is positive (negative): conditional integration."""
        winding = (high & (self.nu_rate > 0)) | (low & (self.nu_rate < 0))
        self.nu = self.nu + np.where(winding, 0.0, self.nu_rate * self.period)
