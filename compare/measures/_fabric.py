"""Contact fabric: Fourier anisotropy a_c, θ_c, Satake tensor, coordination,
direction densities — of a :class:`compare.Sample`, a DEM region or the
model at a state, by one formula.

References: Satake (1982) fabric tensor; Rothenburg & Bathurst (1989)
second-order density E(θ) = (1/2π)[1 + a_c cos 2(θ − θ_c)]; Thornton (2000)
mechanical coordination number.  Definitions: docs/measures.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._angles import TWO_PI, axial_from_phasor
from ..sources._samples import CONTACT_MODES, Sample

__all__ = ["Fabric", "fabric", "DirectionDensity", "direction_density", "mode_fractions"]



@dataclass(frozen=True, eq=False)
class Fabric:
    """Fabric of a region (DEM) or of a model density Φ(θ).

    a_c : float
        Second-order anisotropy, a_c = 2|⟨e^{2iθ}⟩| = 2(F₁ − F₂).
    theta_c : float
        Major direction (rad from x1, in (−π/2, π/2]), ½ arg ⟨e^{2iθ}⟩.
    F : (2, 2) ndarray
        Satake tensor ⟨n ⊗ n⟩ = ½ I + (a_c/4) R(θ_c), trace 1.
    a4, a6 : float
        |⟨e^{4iθ}⟩| and |⟨e^{6iθ}⟩|: 1 for a square (a4) and a hexagonal (a6)
        lattice, whose a_c = 0.
    n_contacts : int
        Contact sides counted (disk–disk, f_n < 0, once per region particle
        of the pair); 0 for a model density.
    n_independent : float
        Independent directions behind the averages: distinct contacts when
        both sides of every contact are in the region (each contact's two
        sides have the same e^{2iθ}); ``inf`` for a model density.
    n_particles : int
        Region particles (0 for a model density).
    Z, Z_mech : float
        Coordination 2N_c/N (= sides / region particles = ∫Φ dθ for the
        model) and Thornton's (2N_c − N₁)/(N − N₀ − N₁) without rattlers
        (``nan`` for a model density).
    n0, n1 : int
        Region particles with 0 and 1 disk–disk compressive contacts
        (boundary contacts do not count, as in dem's history.csv: a disk
        held only by a platen or the membrane is a rattler).
    noise_floor : float
        √(π/N) with N = n_independent: the mean of â_c for an isotropic
        sample; a_c below it is noise.
    a_c_se, theta_c_se : float
        √(2/N) and 1/(a_c √(2N)) (rad).
    """

    a_c: float
    theta_c: float
    F: np.ndarray = field(repr=False)
    a4: float
    a6: float
    n_contacts: int
    n_independent: float
    n_particles: int
    Z: float
    Z_mech: float
    n0: int
    n1: int
    noise_floor: float
    a_c_se: float
    theta_c_se: float

    @property
    def phasor(self) -> complex:
        """A = a_c e^{2iθ_c}, the quantity scored (docs/compare.md, "Scores")."""
        return complex(self.a_c * np.exp(2j * self.theta_c))


def _fabric(z2: complex, z4: complex, z6: complex, F: np.ndarray, *, n_contacts: int,
            n_independent: float, n_particles: int, Z: float, Z_mech: float,
            n0: int, n1: int) -> Fabric:
    a_c, theta_c = axial_from_phasor(z2)
    F = np.array(F, dtype=float)
    F.flags.writeable = False
    if np.isinf(n_independent):
        noise, se_a, se_t = 0.0, 0.0, 0.0
    elif n_independent > 0:
        noise = float(np.sqrt(np.pi / n_independent))
        se_a = float(np.sqrt(2.0 / n_independent))
        se_t = float(1.0 / (a_c * np.sqrt(2.0 * n_independent))) if a_c > 0 else float("inf")
    else:
        noise = se_a = se_t = float("nan")
    return Fabric(a_c=a_c, theta_c=theta_c, F=F, a4=float(abs(z4)), a6=float(abs(z6)),
                  n_contacts=int(n_contacts), n_independent=float(n_independent),
                  n_particles=int(n_particles), Z=float(Z), Z_mech=float(Z_mech),
                  n0=int(n0), n1=int(n1), noise_floor=noise, a_c_se=se_a, theta_c_se=se_t)


def _coordination(sample) -> tuple[float, float, int, int]:
    z = sample.total / sample.n_particles
    if sample.degree is None:  # the model: no rattlers
        return z, float("nan"), 0, 0
    deg, n = sample.degree, sample.n_particles
    n0 = int(np.count_nonzero(deg == 0))
    n1 = int(np.count_nonzero(deg == 1))
    zm = (sample.total - n1) / (n - n0 - n1) if n - n0 - n1 > 0 else float("nan")
    return z, zm, n0, n1


def fabric(sample: Sample) -> Fabric:
    """Contact fabric of a :class:`compare.Sample` (a DEM region or the model
    at a state; SI, angles in rad from x1).

    Phasor Z_c = Σ w e^{2iθ} / Σ w: a_c = 2|Z_c|, θ_c = ½ arg Z_c (Rothenburg
    & Bathurst 1989); Satake tensor F = Σ w n ⊗ n / Σ w = ½ I + (a_c/4) R(θ_c)
    (Satake 1982); Z = Σ w / particles and, for the DEM, Z_mech (Thornton
    2000); noise floor and standard errors from the number of independent
    contacts (see :class:`Fabric`; 0 for the model, which has no sampling
    error).  For the DEM w = 1 per contact side (each contact counted from
    both particles in the region), for the model w = Φ(θ) Δθ (1.3).

    >>> import pandas as pd, dem
    >>> from compare import dem_sample
    >>> p = pd.DataFrame({"id": range(3), "x": [0.0, 0.01, 0.0], "y": [0.0, 0.0, 0.01],
    ...                   "r": 0.005, "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    >>> c = pd.DataFrame({"i": [0, 0], "j": [1, 2], "cx": 0.0, "cy": 0.0, "nx": [1.0, 0.0],
    ...                   "ny": [0.0, 1.0], "fn": [-1.0, -3.0], "ft": 0.0})
    >>> f = fabric(dem_sample(dem.Snapshot.from_frames(p, c)))
    >>> f.n_contacts, round(f.a_c, 12), round(f.Z, 4), f.n1, f.F.round(3).tolist()
    (4, 0.0, 1.3333, 2, [[0.5, 0.0], [0.0, 0.5]])
    """
    th = sample.theta
    z, zm, n0, n1 = _coordination(sample)
    n_contacts = sample.n_sides if sample.source == "dem" else 0
    if th.size == 0:
        nan = complex(np.nan, np.nan)
        return _fabric(nan, nan, nan, np.full((2, 2), np.nan), n_contacts=0, n_independent=0.0,
                       n_particles=sample.n_particles, Z=z, Z_mech=zm, n0=n0, n1=n1)
    c, s = np.cos(th), np.sin(th)
    mean = sample.mean
    F = np.array([[mean(c * c), mean(c * s)], [mean(c * s), mean(s * s)]])
    e2 = np.exp(2j * th)
    n_part = sample.n_particles if sample.source == "dem" else 0
    return _fabric(mean(e2), mean(e2 * e2), mean(e2 ** 3), F, n_contacts=n_contacts,
                   n_independent=sample.n_independent, n_particles=n_part,
                   Z=z, Z_mech=zm, n0=n0, n1=n1)


@dataclass(frozen=True, eq=False)
class DirectionDensity:
    """Contact directions binned over [0, 2π): comparable to the model's Φ.

    theta : (B,) ndarray
        Bin centres 2πk/B (rad from x1), bins [θ_k − Δ/2, θ_k + Δ/2).
    density : (B,) ndarray
        Contacts per particle per radian; Σ density · Δ = Z.
    by_mode : dict[str, (B,) ndarray]
        The same split by contact mode (empty unless asked for); the
        modes sum to ``density``.
    bin_width : float
        Δ = 2π/B (rad).
    Z : float
        Coordination of the region (Σ density · Δ).
    n_particles : int
        Region particles (0 for a model density).
    counts : (B,) int ndarray or None
        Contact sides per bin (None for a model density).
    density_se : (B,) ndarray or None
        Poisson standard error of ``density`` (√count / (N Δ); the two sides
        of a contact fall in different bins).
    fn_mean : (B,) ndarray or None
        Mean |f_n| of the bin's contacts, Σ w |f_n| / Σ w (N per unit
        thickness; the DEM's mean over the contact sides, the model's
        Φ-weighted mean over its grid nodes); NaN where the bin is empty.
    """

    theta: np.ndarray
    density: np.ndarray
    by_mode: dict
    bin_width: float
    Z: float
    n_particles: int
    counts: np.ndarray | None = None
    density_se: np.ndarray | None = None
    fn_mean: np.ndarray | None = None

    @property
    def mode_fraction(self) -> dict:
        """Fraction of each mode among the contacts of each bin (nan where empty)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return {m: np.where(self.density > 0, d / self.density, np.nan)
                    for m, d in self.by_mode.items()}


def _bins(bins: int) -> tuple[np.ndarray, float]:
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins = {bins!r}; expected a positive integer")
    bins = int(bins)
    return TWO_PI * np.arange(bins) / bins, TWO_PI / bins


def direction_density(sample: Sample, bins: int = 36, *, by_mode: bool = False) -> DirectionDensity:
    """Histogram of the contact directions of a :class:`compare.Sample`,
    normalised as Φ: density_k = Σ_bin w / (N Δ), N the sample's particles,
    so ∫ density dθ = Z (comparable to the model's Φ, ∫Φ dθ = contacts per
    particle).  Bins [θ_k − Δ/2, θ_k + Δ/2) with θ_k = 2πk/B.  With
    ``by_mode`` the weights are split by the contact mode (MS, GS+, GS−), for
    the mode fractions by direction; ``fn_mean`` the bin's mean |f_n|
    (weighted by w).  For the model (the grid of
    :func:`compare.density_sample`, whose nodes never fall on a bin edge for
    B dividing the grid size) a bin holds the midpoint rule of ∫_bin Φ dθ.

    >>> import pandas as pd, dem
    >>> from compare import dem_sample
    >>> p = pd.DataFrame({"id": range(2), "x": [0.0, 0.01], "y": 0.0,
    ...                   "r": 0.005, "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    >>> c = pd.DataFrame({"i": [0], "j": [1], "cx": 0.0, "cy": 0.0, "nx": [1.0],
    ...                   "ny": [0.0], "fn": [-1.0], "ft": 0.0})
    >>> d = direction_density(dem_sample(dem.Snapshot.from_frames(p, c)), bins=4)
    >>> d.counts.tolist(), round(float(np.sum(d.density) * d.bin_width), 12)
    ([1, 0, 1, 0], 1.0)
    """
    centres, width = _bins(bins)
    nb = centres.size
    k = np.floor((sample.theta + 0.5 * width) / width).astype(np.int64) % nb
    norm = sample.n_particles * width
    total = np.bincount(k, weights=sample.weight, minlength=nb)
    density = total / norm
    force = np.bincount(k, weights=sample.weight * np.abs(sample.fn), minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        fn_mean = np.where(total > 0, force / total, np.nan)
    modes = {}
    if by_mode:
        modes = {m: np.bincount(k[sample.mode == m], weights=sample.weight[sample.mode == m],
                                minlength=nb) / norm for m in CONTACT_MODES}
    counts = se = None
    if sample.source == "dem":
        counts = np.bincount(k, minlength=nb)
        se = np.sqrt(counts) / norm
    n_part = sample.n_particles if sample.source == "dem" else 0
    return DirectionDensity(theta=centres, density=density, by_mode=modes, bin_width=width,
                            Z=sample.total / sample.n_particles, n_particles=n_part,
                            counts=counts, density_se=se, fn_mean=fn_mean)


def mode_fractions(sample: Sample) -> dict:
    """Fraction of the sample's contacts in each mode, {``MS``, ``GS+``,
    ``GS-``}: Σ w·1[mode] / Σ w (DEM: of the contact sides; model: of ∫Φ
    over the active directions); absent modes count 0, NaN for an empty
    sample.  Sliding (gross slip) is GS+ and GS− together."""
    if sample.n_sides == 0:
        return {m: float("nan") for m in CONTACT_MODES}
    return {m: float(np.sum(sample.weight[sample.mode == m]) / sample.total) for m in CONTACT_MODES}
