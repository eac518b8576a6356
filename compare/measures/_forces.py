"""Force anisotropy (a_n, θ_n, a_t, θ_t) and the strong force network of a
:class:`compare.Sample` (a DEM region or the model at a state), one formula.

References: Rothenburg & Bathurst (1989) directional mean forces
f̄_n(θ) = f₀[1 + a_n cos 2(θ − θ_n)], f̄_t(θ) = −f₀ a_t sin 2(θ − θ_t) and the
stress–force–fabric relation; Radjai et al. (1998) strong network
|f_n| > ⟨|f_n|⟩.  Definitions: docs/measures.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._angles import axial_from_phasor, wrap_axial

if TYPE_CHECKING:
    from ..sources._samples import Sample

__all__ = ["ForceAnisotropy", "force_anisotropy", "q_over_p_from_anisotropy"]


@dataclass(frozen=True)
class ForceAnisotropy:
    """Directional mean contact forces of a region (DEM) or of the model.

    f0 : float
        Mean normal force, N (per unit thickness), with the paper's sign:
        f0 < 0 in compression.  f̄_n(θ) = f0[1 + a_n cos 2(θ − θ_n)].
    a_n, theta_n : float
        Normal-force anisotropy and its major direction (rad from x1, in
        (−π/2, π/2]).
    a_t, theta_t : float
        Tangential-force anisotropy, f̄_t(θ) = −f0 a_t sin 2(θ − θ_t).
    a_n_se, theta_n_se, a_t_se, theta_t_se : float
        Standard errors: delta method for the ratio estimator, including the
        fabric estimated from the same sample when a_c, θ_c are not given,
        over n_independent contacts; 0 for a model density.
    a_c, theta_c : float
        The fabric used in the weights w = 1 + a_c cos 2(θ − θ_c).
    mean_fn : float
        Plain mean ⟨f_n⟩ over the contacts, N (< 0 in compression).
    strong_fraction : float
        Fraction of contacts with |f_n| > ⟨|f_n|⟩ (Radjai et al. 1998).
    strong_share : float
        Their share of Σ|f_n|.
    n_contacts : int
        Contact sides used (see :class:`compare.Fabric`); 0 for a model.
    n_independent : float
        Independent contacts behind the averages (``inf`` for a model).
    """

    f0: float
    a_n: float
    theta_n: float
    a_t: float
    theta_t: float
    a_n_se: float
    theta_n_se: float
    a_t_se: float
    theta_t_se: float
    a_c: float
    theta_c: float
    mean_fn: float
    strong_fraction: float
    strong_share: float
    n_contacts: int
    n_independent: float


def _weights(theta, a_c, theta_c):
    if not 0 <= a_c < 1:
        raise ValueError(f"a_c = {a_c!r}; the weights w = 1 + a_c cos 2(θ − θ_c) need 0 <= a_c < 1")
    return 1.0 + a_c * np.cos(2.0 * (np.asarray(theta) - theta_c))


def _se(u: np.ndarray, zn: complex, n_ind: float) -> tuple[float, float]:
    """SE of (a, θ) from the influence terms u of Z = (a/2) e^{2iθ}:
    the mean of u has SE std(u)/√N per component (radial → a, tangential → θ)."""
    a = 2.0 * abs(zn)
    rot = u * np.exp(-1j * np.angle(zn))
    s_r = float(np.std(rot.real) / np.sqrt(n_ind))
    s_t = float(np.std(rot.imag) / np.sqrt(n_ind))
    return 2.0 * s_r, (s_t / a if a > 0 else float("inf"))


def _weight_influence(th, g, fn, w, z, f0, zc):
    """Influence on Z = mean(g e^{2iθ}/w) / mean(f_n/w) of the fabric phasor
    Z_c estimated from the same sample, through w = 1 + Re(2 Z̄_c e^{2iθ}):
    the fabric's sampling fluctuation partly cancels in Z, so leaving it out
    overstates SE(a_n) (by 1.8× at a_c = 0.25 in the tests)."""
    e2 = np.exp(2j * th)
    c2, s2 = e2.real, e2.imag
    d_a = 2.0 * (e2 - zc)          # influence of A_c = 2 Z_c, per sample
    out = np.zeros(th.size, dtype=complex)
    for basis, comp in ((c2, d_a.real), (s2, d_a.imag)):
        d_s = -np.mean(g * e2 * basis / w ** 2)
        d_b = -np.mean(fn * basis / w ** 2)
        out += (d_s - z * d_b) / f0 * comp
    return out


def _strong(fn, weight_of) -> tuple[float, float, float]:
    """(⟨f_n⟩, fraction, share) with averages ``weight_of(g)`` = ⟨g⟩."""
    mean_fn = float(weight_of(fn))
    strong = (np.abs(fn) > abs(mean_fn)).astype(float)
    total = weight_of(np.abs(fn))
    return mean_fn, float(weight_of(strong)), float(weight_of(strong * np.abs(fn)) / total)


def force_anisotropy(sample: Sample, *, a_c: float | None = None,
                     theta_c: float | None = None) -> ForceAnisotropy:
    """Normal and tangential force anisotropy of a :class:`compare.Sample`
    (a DEM region or the model at a state).

    Estimator with inverse-density weights w = 1 + a_c cos 2(θ − θ_c) (a_c,
    θ_c of the same sample unless given), ⟨g⟩ = Σ ω g / Σ ω with the
    sample's weights ω (DEM: the mean over contact sides; model: ∫Φ g dθ / ∫Φ dθ):

    f₀ = ⟨f_n / w⟩;
    Z_n = ⟨f_n e^{2iθ} / w⟩ / f₀, a_n = 2|Z_n|, θ_n = ½ arg Z_n;
    Z_t = ⟨f_t e^{2iθ} / w⟩ / f₀, a_t = 2|Z_t|, θ_t = ½(arg Z_t + π/2)

    (Rothenburg & Bathurst 1989; for a second-order Φ = (Z/2π) w this gives
    f₀, a_n, θ_n, a_t, θ_t of the model's force functions exactly), and the
    strong network |f_n| > ⟨|f_n|⟩ (Radjai et al. 1998; for the model it sees
    only the directional variation of the mean force, so it does not compare
    with the DEM's).  Forces in N per unit thickness, angles in rad from x1.
    Standard errors for the DEM only (0 for the model).

    Contacts at 45° and 225° carrying 1 N, at 135° and 315° carrying 3 N
    (the grid of :func:`compare.density_sample` with K = 4, weight π/2 each):
    the major direction of the normal force is 135° = −45° (axial):

    >>> from compare import density_sample
    >>> f = force_anisotropy(density_sample([1.0, 1.0, 1.0, 1.0], [-1.0, -3.0, -1.0, -3.0]))
    >>> f.f0, f.a_n, round(f.theta_n, 6), f.strong_fraction, f.strong_share
    (-2.0, 1.0, -0.785398, 0.5, 0.75)
    """
    if sample.n_sides == 0:
        raise ValueError("the sample has no compressive contacts")
    th, fn, ft, mean = sample.theta, sample.fn, sample.ft, sample.mean
    own_weights = a_c is None and theta_c is None
    e2 = np.exp(2j * th)
    fab_z = complex(mean(e2))
    if a_c is None or theta_c is None:
        a2, t2 = axial_from_phasor(fab_z)
        a_c = a2 if a_c is None else a_c
        theta_c = t2 if theta_c is None else theta_c
    w = _weights(th, a_c, theta_c)
    f0 = float(mean(fn / w).real)           # real fn: the mean is real
    zn = complex(mean(fn * e2 / w) / f0)
    zt = complex(mean(ft * e2 / w) / f0)
    a_n, theta_n = axial_from_phasor(zn)
    a_t = 2.0 * abs(zt)
    theta_t = float(wrap_axial(0.5 * (np.angle(zt) + 0.5 * np.pi)))
    se = (0.0, 0.0, 0.0, 0.0)
    if np.isfinite(sample.n_independent):  # the DEM: weights 1, means over sides
        u_n = fn / w * (e2 - zn) / f0
        u_t = (ft * e2 - fn * zt) / w / f0
        if own_weights:
            u_n = u_n + _weight_influence(th, fn, fn, w, zn, f0, fab_z)
            u_t = u_t + _weight_influence(th, ft, fn, w, zt, f0, fab_z)
        se = _se(u_n, zn, sample.n_independent) + _se(u_t, zt, sample.n_independent)
    mean_fn, frac, share = _strong(fn, mean)
    n_contacts = sample.n_sides if sample.source == "dem" else 0
    return ForceAnisotropy(f0=f0, a_n=a_n, theta_n=theta_n, a_t=a_t, theta_t=theta_t,
                           a_n_se=se[0], theta_n_se=se[1], a_t_se=se[2], theta_t_se=se[3],
                           a_c=float(a_c), theta_c=float(theta_c), mean_fn=mean_fn,
                           strong_fraction=frac, strong_share=share,
                           n_contacts=n_contacts, n_independent=sample.n_independent)


def q_over_p_from_anisotropy(a_c: float, a_n: float, a_t: float) -> float:
    """Stress–force–fabric relation for coaxial directions,
    q/p = (σ₁ − σ₂)/(σ₁ + σ₂) = (a_c + a_n + a_t)/(2 + a_c a_n)
    (Rothenburg & Bathurst 1989; exact for second-order densities and
    equal branch lengths, ≈ ½(a_c + a_n + a_t) for small anisotropies).

    >>> round(q_over_p_from_anisotropy(0.2, 0.4, 0.1), 6)
    0.336538
    """
    return (a_c + a_n + a_t) / (2.0 + a_c * a_n)
