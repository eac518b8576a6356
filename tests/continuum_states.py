"""Random model states for the continuum tests (seeded).

Parameter sets span isotropic and anisotropic χ, χ*, φ, any direction m,
μ from 0.1 to 0.8 and k_GS ≠ k_MS; strains are general (non-symmetric)
2×2 arrays of magnitude up to a few percent (beyond f_initial/(2R kn) = 2.5 %,
so contact is lost in some directions) and curvatures up to ~ strain/R.
"""

import numpy as np

import continuum

PARAM_SETS = [
    continuum.paper_params(),
    continuum.paper_params(chi=0.4, chi_star=0.3, phi=0.7, m_angle=0.3, mu=0.3,
                           k_gs=100.0, k_ms=300.0),
    continuum.paper_params(chi=1.0, chi_star=1.0, phi=-2.1, m_angle=2.5, mu=0.8,
                           k_gs=0.0, k_ms=1000.0, nu0=0.15),
    continuum.paper_params(chi=0.05, chi_star=0.9, phi=3.0, m_angle=-1.0, mu=0.1,
                           k_gs=500.0, k_ms=50.0, kt=2e7, nu0=0.28),
]


def random_states(p, n, seed, symmetric=False, curvature=True):
    """n states (eps (n, 2, 2), kappa (n, 2)) of mixed magnitudes."""
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-3.5, -1.3, size=(n, 1, 1))
    eps = rng.normal(size=(n, 2, 2)) * scale
    if symmetric:
        eps = 0.5 * (eps + np.swapaxes(eps, -1, -2))
    kappa = rng.normal(size=(n, 2)) * scale[:, 0] / p.R if curvature else np.zeros((n, 2))
    return eps, kappa


def closed_and_quadrature(p, parts):
    """The states ``parts`` (a list of :func:`random_states` results) joined,
    and the stress of each by the closed form and by the quadrature:
    (eps, kappa, closed, quadrature)."""
    eps = np.concatenate([e for e, _ in parts])
    kappa = np.concatenate([c for _, c in parts])
    return (eps, kappa, continuum.stress(p, eps, kappa, method="closed"),
            continuum.stress(p, eps, kappa, method="quadrature"))


def state_levels(p, ref):
    """Each state's own level of σ and of μ (the stress ``ref``), with floors
    where they vanish: no contact (σ = 0), and κ = 0 (μ = 0 exactly; the
    quadrature sums terms of size |σ|R, so its rounding is ~1e-14 |σ|R): μ is
    measured against at least 1e-4 R|σ|."""
    s_level = np.maximum(np.abs(ref.sigma).max(axis=(-1, -2)), 1e-6 * abs(p.f_initial) / p.R)
    return s_level, np.maximum(np.abs(ref.couple).max(-1), 1e-4 * p.R * s_level)


def agreement(a, b, scale):
    """max |a − b| of each state over its components, relative to ``scale``."""
    return np.abs(a - b).max(axis=tuple(range(1, a.ndim))) / scale
