"""Shear band of a DEM biaxial run: direction, position and thickness of the
band of local shear strain, and the onset of localisation.

* Band scan (a Radon-type scan; docs/measures.md, "Shear band"): for each band
  direction β (band at β to x1, counter-clockwise, 1° steps over [0°, 180°))
  the particles are projected on the band normal n(β) = (−sin β, cos β),
  ξ = x · n, and the mean of the field (the shear strain γ of
  :func:`compare._strain.local_strain`) is taken in strips parallel to the
  band; the band contrast is max strip mean / overall mean, its
  *concentration* that strip's mean / the mean of the other scanned disks.
  The same scan of the field with its values shuffled among the disks gives
  the concentration that heterogeneity alone produces (the mean over
  :data:`SHUFFLES` permutations); the ratio of the two is the *localisation*
  ratio.  Why the concentration and not the contrast: a band's contrast is
  bounded by the inverse of the strip's share of the scanned disks (all the
  strain in the strip), about 6 for 1000 disks at aspect ratio 2 and 12 for
  4000, so the same band has a smaller contrast in a smaller specimen; its
  concentration does not depend on the specimen's size, and the two agree
  as the strip's share goes to 0 (docs/measures.md, "Shear band").
* Onset of localisation (:func:`localisation_onset`): the first window of
  axial strain that starts two consecutive windows, each with a localisation
  ratio ≥ :data:`LOCALISATION_ONSET` (a random field has a ratio of 1), showing the same band (directions
  within :data:`PERSIST_ANGLE`, positions within :data:`PERSIST_SHIFT`
  d).  One window alone is not enough: transient microbands (Kuhn 1999) give
  high contrasts before the peak.
* Thickness, two estimators, in mean particle diameters d: the FWHM of a
  Gaussian fitted to the 0.5 d profile of the strain across the band
  (:func:`band_scan`), and the erf fit of the tangential displacement across
  the band, u_t(ξ) = u₀ + (Δ/2)[1 + erf((ξ − ξ₀)/(√2 w))], whose strain is a
  Gaussian of σ = w, FWHM = 2.355 w (:func:`displacement_width`).  The
  first is broadened by the 1.5 d neighbourhood of the local strain
  (FWHM² ≈ W² + (1.3 d)² for a planted band of strain FWHM W); the second
  uses the displacements themselves and is not.  Apply the same estimators
  to the model's profiles.
* :func:`analyse_band`: the whole run — windows of axial strain, the onset,
  and the band of the strain accumulated from the peak of q/p to the end.

References: Falk & Langer (1998) local strain; Bardet & Proubet (1991) band
thickness of 2D disk assemblies; Kuhn (1999) transient microbands.
Definitions: docs/measures.md, "Local strain" and "Shear band".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._band_width import _normal, displacement_width, gaussian_fwhm
from ._records import Record
from ._strain import NEIGHBOUR_RADIUS, _aligned, local_strain
from ._strips import band_strips
from ._stress import run_q_over_p

if TYPE_CHECKING:
    import dem

    from ..sources._snapshot_cache import CachedRun

__all__ = ["LOCALISATION_ONSET", "PERSIST_ANGLE", "PERSIST_SHIFT", "STRIP_WIDTH",
           "BAND_STRIP_WIDTH", "PLATEN_EXCLUSION", "SHUFFLES",
           "BandScan", "StrainWindow", "ShearBand", "BandAnalysis",
           "strip_profile", "band_scan", "shuffled_scan", "shuffled_contrast",
           "away_from_platens", "localisation_onset", "analyse_band"]

#: onset threshold: band concentration / concentration of the shuffled field
LOCALISATION_ONSET = 2.0
#: permutations of the field whose mean concentration (and contrast) is the reference
SHUFFLES = 8
#: degrees: two consecutive windows show the same band if their directions
#: differ by at most this (modulo 180°) ...
PERSIST_ANGLE = 10.0
#: ... and their positions ξ₀ by at most this many mean diameters
PERSIST_SHIFT = 5.0
#: mean diameters: strip width of the scans of the window (incremental) fields
STRIP_WIDTH = 5
#: mean diameters: strip width of the scan of the accumulated field after the peak
BAND_STRIP_WIDTH = 8
#: mean diameters: disks whose centre is closer than this to a platen are left out
PLATEN_EXCLUSION = 3.0

_SCAN_STEP_DEG = 1.0  # degrees between scanned band directions
#: strip means within this relative margin of each other are a tie (the same
#: disks in the best strip over several directions give one mean, summed in
#: another order: equal but for the last bits)
TIE_RTOL = 1e-12
_MIN_PER_BIN = 5  # disks per 1 d bin, on average over a strip, for the strip to count


@dataclass(frozen=True)
class BandScan(Record):
    """The band of a field found by :func:`band_scan`.

    beta_deg : float
        Band direction, degrees counter-clockwise from x1, in [0, 180).
    angle_to_x1_deg : float
        Acute angle between band and x1, min(β, 180° − β), 0 … 90.
    contrast : float
        Max strip mean / overall mean of the field (1 for a uniform field).
    concentration : float
        That strip's mean / the mean of the other scanned disks (1 for a
        uniform field; contrast = concentration / (f · concentration + 1 − f)
        with f the strip's share of the scanned disks).
    xi0 : float
        Band position along its normal n = (−sin β, cos β): ξ₀ = x · n of the
        band centre line, m (origin of the coordinates of x).
    thickness_d : float
        FWHM of a Gaussian fitted to the 0.5 d profile of the field across
        the band, mean diameters; nan if the fit fails or is rejected.
    """

    beta_deg: float
    angle_to_x1_deg: float
    contrast: float
    concentration: float
    xi0: float
    thickness_d: float

    @property
    def beta(self) -> float:
        """β in rad."""
        return math.radians(self.beta_deg)

    @property
    def normal(self) -> np.ndarray:
        """n(β) = (−sin β, cos β)."""
        return _normal(self.beta)


@dataclass(frozen=True)
class StrainWindow(Record):
    """Band scan of the incremental shear strain over one window of axial
    strain, snapshots k0 → k1 (fields of :class:`BandScan`, then):

    k0, k1 : int
        Snapshot indices of the window.
    eps_from, eps_to : float
        Axial strain −ε₂₂ at k0 and k1 (compression > 0).
    contrast_shuffled, concentration_shuffled : float
        Contrast and concentration of the same scan with γ shuffled among the
        scanned disks, means over :data:`SHUFFLES` permutations.
    localisation : float
        concentration / concentration_shuffled.
    """

    beta_deg: float
    angle_to_x1_deg: float
    contrast: float
    concentration: float
    xi0: float
    thickness_d: float
    k0: int
    k1: int
    eps_from: float
    eps_to: float
    contrast_shuffled: float
    concentration_shuffled: float
    localisation: float


@dataclass(frozen=True)
class ShearBand(Record):
    """The band of the shear strain accumulated from snapshot k0 (the peak of
    q/p) to k1 (the end of the run), scanned with strips
    :data:`BAND_STRIP_WIDTH` d wide (fields as :class:`StrainWindow`, plus):

    thickness_erf_d : float
        :func:`displacement_width`: strain FWHM 2.355 w of the erf fit of the
        tangential displacement across the band, mean diameters (nan if the
        fit fails).
    thickness_windows_median_d : float
        Median ``thickness_d`` of the windows that start at or after the
        peak (nan if none has a thickness).
    """

    beta_deg: float
    angle_to_x1_deg: float
    contrast: float
    concentration: float
    xi0: float
    thickness_d: float
    contrast_shuffled: float
    concentration_shuffled: float
    localisation: float
    thickness_erf_d: float
    k0: int
    k1: int
    eps_from: float
    eps_to: float
    thickness_windows_median_d: float


@dataclass(frozen=True)
class BandAnalysis(Record):
    """Result of :func:`analyse_band`.

    windows : tuple of :class:`StrainWindow`
        Consecutive windows of axial strain.
    onset : :class:`StrainWindow` or None
        The first window of a persistent band (:func:`localisation_onset`).
    band : :class:`ShearBand`
        The band after the peak.
    peak_q_over_p, peak_axial_strain : float
        max over the snapshots of q/p at each snapshot's instant (by
        default the interior Love–Weber q/p, :func:`compare.love_weber`)
        and the boundary −ε₂₂ of that snapshot (``band.k0``).
    window : float
        Requested window of axial strain.
    localisation_onset, strip_width_d, band_strip_width_d, neighbour_radius_d
        The constants used (:data:`LOCALISATION_ONSET`, :data:`STRIP_WIDTH`,
        :data:`BAND_STRIP_WIDTH`, :data:`compare._strain.NEIGHBOUR_RADIUS`).
    """

    windows: tuple[StrainWindow, ...]
    onset: StrainWindow | None
    band: ShearBand
    peak_q_over_p: float
    peak_axial_strain: float
    window: float
    localisation_onset: float = LOCALISATION_ONSET
    strip_width_d: int = STRIP_WIDTH
    band_strip_width_d: int = BAND_STRIP_WIDTH
    neighbour_radius_d: float = NEIGHBOUR_RADIUS

    @classmethod
    def _readers(cls):
        """The windows a list, the onset None or a window, the band."""
        return {"windows": lambda ws: tuple(StrainWindow.from_dict(w) for w in ws),
                "onset": lambda w: None if w is None else StrainWindow.from_dict(w),
                "band": ShearBand.from_dict}


def strip_profile(xi: np.ndarray, value: np.ndarray, d: float, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``value`` (N,) in strips ``width`` mean diameters wide across
    coordinates ``xi`` (N,) m: moving windows of ``width`` whole 1 d bins
    starting at min ξ (:func:`compare.band_strips`).

    Returns (centres (K,) m, means (K,)) of the strips whose disks number at
    least 5 per bin on average (5 · width); others are left out.

    >>> c, m = strip_profile(np.arange(60.0) / 6, np.ones(60), 1.0, 2)
    >>> c.tolist()[:3], m.tolist()[:3]
    ([1.0, 2.0, 3.0], [1.0, 1.0, 1.0])
    """
    xi = np.asarray(xi, dtype=float)
    lo = float(xi.min())
    n_bins = int(np.floor((xi.max() - lo) / d)) + 1
    if n_bins < width:
        return np.empty(0), np.empty(0)
    s = band_strips(xi, value, origin=lo, bin_width=d, n_bins=n_bins, window=width,
                    min_count=_MIN_PER_BIN * width)
    m = s.count >= _MIN_PER_BIN * width
    return s.centre[m], s.value[m]


def _check_field(x, value, keep) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise ValueError(f"x.shape = {x.shape}; expected (N, 2)")
    n = x.shape[0]
    value = np.asarray(value, dtype=float)
    if value.shape != (n,):
        raise ValueError(f"value.shape = {value.shape}; expected ({n},)")
    keep = np.ones(n, bool) if keep is None else np.asarray(keep, dtype=bool)
    if keep.shape != (n,):
        raise ValueError(f"keep.shape = {keep.shape}; expected ({n},)")
    return x, value, keep


def band_scan(x: np.ndarray, value: np.ndarray, d: float, keep: np.ndarray | None = None,
              strip: int = STRIP_WIDTH,
              betas_deg: ArrayLike | None = None) -> BandScan:
    """Direction, position and thickness of the band of ``value``.

    ``x`` ((N, 2) ndarray, m): positions; ``value`` (N,): the field (nan
    values are ignored); ``d`` (m): mean particle diameter; ``keep`` (N,)
    bool: the disks scanned (None: all); ``strip`` (mean diameters): strip
    width; ``betas_deg``: directions scanned (default 0°, 1°, …, 179°).

    For each β the mean of the field in strips ``strip`` d wide parallel to
    the band (:func:`strip_profile` of ξ = x · n(β)); the band is the
    (β, strip) of the largest strip mean, contrast = that mean / overall
    mean (ties: the first β), concentration = that mean / the mean of the
    other disks (nan if they have none or a mean ≤ 0).  Its thickness is the FWHM of a Gaussian
    fitted to the 0.5 d profile over ξ₀ ± 10 d (initial σ 1.5 d), kept if
    the amplitude is positive, the centre within 5 d of ξ₀ and
    0.3 < FWHM < 15 d, nan otherwise.  The loop runs over directions; each
    direction is vectorised over the disks.

    Resolution: the direction is found to the scan step when the strips are
    no wider than the band.  Strips wider than the band hold it whole over a
    range of directions, where the contrast is flat (to 0.5 % over ±2° for a
    6 d band and 8 d strips across a 40 d specimen): the direction is then
    known to a few degrees only, and ties are decided by noise.

    >>> rng = np.random.default_rng(0)
    >>> x = rng.uniform(0.0, 60.0, (6000, 2))
    >>> xi = x @ np.array([-np.sin(np.radians(30)), np.cos(np.radians(30))])
    >>> g = 0.1 + np.exp(-0.5 * ((xi - 10.0) / 2.0) ** 2)
    >>> b = band_scan(x, g, 1.0, strip=3)
    >>> round(b.beta_deg, 9), round(b.xi0), round(b.thickness_d, 1)
    (30.0, 10, 4.7)
    """
    x, value, keep = _check_field(x, value, keep)
    if betas_deg is None:
        betas_deg = np.arange(0.0, 180.0, _SCAN_STEP_DEG)
    xs, vs = x[keep], value[keep]
    good = np.isfinite(vs)
    xs, vs = xs[good], vs[good]
    if vs.size == 0:
        raise ValueError("no finite values among the scanned disks (check keep=)")
    mean = vs.mean()
    best = (-1.0, 0.0, 0.0)
    for b in np.radians(betas_deg):  # over directions, not particles
        c_xi, prof = strip_profile(xs @ _normal(b), vs, d, strip)
        if not prof.size:
            continue
        top = prof.max()
        if top / mean > best[0] + TIE_RTOL * abs(best[0]):
            first = np.argmax(prof >= top - TIE_RTOL * abs(top))
            best = (top / mean, b, c_xi[first])
    c, b, xi0 = best
    xi = xs @ _normal(b)
    thick = gaussian_fwhm(xi, vs, xi0, d)
    bd = float(np.degrees(b))
    return BandScan(beta_deg=bd, angle_to_x1_deg=min(bd, 180.0 - bd), contrast=float(c),
                    concentration=_concentration(xi, vs, xi0, d, strip), xi0=float(xi0),
                    thickness_d=thick)


def _concentration(xi: np.ndarray, v: np.ndarray, centre: float, d: float, width: int) -> float:
    """Mean of ``v`` in the strip of :func:`strip_profile` centred at
    ``centre`` (its 1 d bins from min ξ) / mean of ``v`` outside it."""
    k = np.floor((xi - xi.min()) / d).astype(int)
    j = int(round((centre - xi.min()) / d - 0.5 * width))
    inside = (k >= j) & (k < j + width)
    if inside.all() or not inside.any():
        return float("nan")
    out = v[~inside].mean()
    return float(v[inside].mean() / out) if out > 0 else float("nan")


def shuffled_scan(x: np.ndarray, value: np.ndarray, d: float, keep: np.ndarray | None,
                  rng: np.random.Generator,
                  strip: int = STRIP_WIDTH) -> BandScan:
    """:func:`band_scan` of ``value`` with its values on the ``keep`` disks
    permuted by ``rng`` (one ``rng.permutation`` call): the contrast and
    concentration heterogeneity alone produces, without any band."""
    x, value, keep = _check_field(x, value, keep)
    shuffled = value.copy()
    shuffled[keep] = rng.permutation(value[keep])
    return band_scan(x, shuffled, d, keep, strip=strip)


def shuffled_contrast(x: np.ndarray, value: np.ndarray, d: float, keep: np.ndarray | None,
                      rng: np.random.Generator,
                      strip: int = STRIP_WIDTH) -> float:
    """The contrast of :func:`shuffled_scan` (one permutation)."""
    return shuffled_scan(x, value, d, keep, rng, strip).contrast


def away_from_platens(x: np.ndarray, boundary: dict, d: float,
                      exclude: float = PLATEN_EXCLUSION) -> np.ndarray:
    """Mask (N,) of the disks whose centre is more than ``exclude`` mean
    diameters d (m) from both platens (``boundary['y_bottom']``,
    ``boundary['y_top']``, m; positions ``x`` (N, 2) m).  Only the platens
    are excluded (membrane disks stay): the band runs between the lateral
    sides and the strips need them.

    >>> away_from_platens(np.array([[0.0, 0.5], [0.0, 2.0], [0.0, 9.5]]),
    ...                   {"y_bottom": 0.0, "y_top": 10.0}, 0.5).tolist()
    [False, True, False]
    """
    x = np.asarray(x, dtype=float)
    yb, yt = float(boundary["y_bottom"]), float(boundary["y_top"])
    return (x[:, 1] > yb + exclude * d) & (x[:, 1] < yt - exclude * d)


def localisation_onset(windows: list[StrainWindow], d: float, threshold: float = LOCALISATION_ONSET,
                       angle_deg: float = PERSIST_ANGLE, shift: float = PERSIST_SHIFT
                       ) -> StrainWindow | None:
    """The first of ``windows`` (a sequence of :class:`StrainWindow`, in
    order of strain) that starts two consecutive windows, each with
    ``localisation`` ≥ ``threshold``, whose directions differ by at most
    ``angle_deg`` (modulo 180°) and positions ξ₀ by at most ``shift`` mean
    diameters d (m); None if there is none."""
    for w0, w1 in zip(windows, windows[1:]):
        db = abs((w1.beta_deg - w0.beta_deg + 90.0) % 180.0 - 90.0)
        if (w0.localisation >= threshold and w1.localisation >= threshold
                and db <= angle_deg and abs(w1.xi0 - w0.xi0) <= shift * d):
            return w0
    return None


def analyse_band(run: dem.Run | CachedRun, window: float = 0.01, seed: int = 0,
                 q_over_p: np.ndarray | None = None) -> BandAnalysis:
    """Band scans of a whole biaxial run.

    ``run``: a :class:`dem.Run` or anything with ``history`` (a DataFrame
    with ``eps22`` per snapshot), ``config``
    (``radius``, m; ``output_every``, axial strain between snapshots),
    ``n_snapshots`` and ``snapshot(k)`` (particles id, x, y, angle; boundary
    ``y_bottom``, ``y_top``).  ``window``: axial strain per window (rounded
    to a whole number of snapshots, at least one); ``seed``: of the
    generator that shuffles the fields (:data:`SHUFFLES` permutations per
    window, then as many for the band); ``q_over_p``: q/p at each
    snapshot's instant (n_snapshots,), by default
    :func:`~compare.measures._stress.run_q_over_p` (Love–Weber over the
    interior region, which needs the snapshots' contacts; the history's q/p
    averages the interval before each snapshot and is not used).  The mean
    diameter is d = 2 · radius.

    1. For consecutive windows k0 → k0 + step, the incremental
       :func:`~compare._strain.local_strain` γ of the disks away from the
       platens, :func:`band_scan` with :data:`STRIP_WIDTH` d strips and the
       means of :data:`SHUFFLES` :func:`shuffled_scan` → :class:`StrainWindow`.
    2. :func:`localisation_onset` of the windows.
    3. From the snapshot of peak ``q_over_p`` to the last one: the accumulated γ,
       :func:`band_scan` with :data:`BAND_STRIP_WIDTH` d strips, its shuffled
       references and :func:`displacement_width` → :class:`ShearBand`.
    """
    h = run.history
    eps = -h["eps22"].to_numpy()
    d = 2.0 * run.config.radius
    step = max(1, int(round(window / run.config.output_every)))
    rng = np.random.default_rng(seed)

    def scan(k0: int, k1: int, strip: int):
        s0, s1 = run.snapshot(k0), run.snapshot(k1)
        x0, x1, _, _ = _aligned(s0, s1)
        gamma = local_strain(x0, x1, d).gamma
        keep = away_from_platens(x0, s0.boundary, d)
        res = band_scan(x0, gamma, d, keep, strip=strip)
        refs = [shuffled_scan(x0, gamma, d, keep, rng, strip=strip) for _ in range(SHUFFLES)]
        ref = {"contrast_shuffled": float(np.mean([r.contrast for r in refs])),
               "concentration_shuffled": float(np.mean([r.concentration for r in refs]))}
        ref["localisation"] = res.concentration / ref["concentration_shuffled"]
        return x0, x1, keep, res, ref

    windows = []
    for k0 in range(0, run.n_snapshots - step, step):
        k1 = k0 + step
        _, _, _, res, ref = scan(k0, k1, STRIP_WIDTH)
        windows.append(StrainWindow(**res.to_dict(), k0=k0, k1=k1, eps_from=float(eps[k0]),
                                    eps_to=float(eps[k1]), **ref))
    q = run_q_over_p(run) if q_over_p is None else np.asarray(q_over_p, dtype=float)
    if q.shape != (run.n_snapshots,):
        raise ValueError(f"q_over_p.shape = {q.shape}; expected ({run.n_snapshots},), one per snapshot")
    kpk = int(np.nanargmax(q))
    onset = localisation_onset(windows, d)
    k0, k1 = kpk, run.n_snapshots - 1
    x0, x1, keep, res, ref = scan(k0, k1, BAND_STRIP_WIDTH)
    after = [w.thickness_d for w in windows
             if w.eps_from >= eps[kpk] - 1e-12 and np.isfinite(w.thickness_d)]
    band = ShearBand(**res.to_dict(), **ref,
                     thickness_erf_d=displacement_width(x0, x1, d, keep, res.beta_deg, res.xi0),
                     k0=k0, k1=k1, eps_from=float(eps[k0]), eps_to=float(eps[k1]),
                     thickness_windows_median_d=float(np.median(after)) if after else float("nan"))
    return BandAnalysis(windows=tuple(windows), onset=onset, band=band,
                        peak_q_over_p=float(q[kpk]), peak_axial_strain=float(eps[kpk]),
                        window=window)
