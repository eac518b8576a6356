"""The one coarse-graining in band coordinates: means over strips parallel to a band.

A band (direction s = (cos β, sin β), normal n = (−sin β, cos β)) gives
each disk a coordinate ξ across it and ζ along it.  :func:`band_strips`
averages any number of per-disk fields over strips of ξ and gives each
strip mean a standard error over segments of the band's length; every
band-coordinate profile of compare is one call of it:

* the strain strips of the band scan (:func:`compare.strip_profile`:
  moving windows of whole 1 d bins, no segments);
* the band's Gaussian thickness profile (0.5 d bins over ±10 d);
* the Cosserat profiles across the band (:func:`compare.band_profiles`:
  cell-area-weighted strips centred on the band, errors over 10 d segments);
* the rotation profile of the report (:func:`compare.rotation_profile`).

The rule.  Points are binned by k = ⌊(ξ − origin)/h⌋ into ``n_bins`` bins of
width h; a strip is ``window`` consecutive bins (strip j holds bins
j … j + window − 1, its centre origin + (j + window/2) h).  A strip's value
is Σ v / Σ w over its points: with w = 1 (no weights) the mean of v; with
extensive values v = q A and their measure w = A (cell areas) the area
average of q.  With segment labels g ∈ [0, G) (e.g.
⌊(ζ − ζ_min)/ℓ⌋), the same ratio is formed in each segment that holds at
least :data:`MIN_PER_SEGMENT` of the strip's points, and the standard error
is the standard deviation (ddof 1) of those segment values over √(their
number), NaN below two segments: the error of a strip mean from its spread
along the band (Lätzel, Luding & Herrmann 2000 average along the band the
same way).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SEGMENT_LENGTH", "MIN_PER_SEGMENT", "Strips", "band_strips", "segment_se", "strip_index"]

#: mean diameters: length of the along-band segments of the standard errors
SEGMENT_LENGTH = 10.0
#: points of a strip in a segment for the segment to count in the standard error
MIN_PER_SEGMENT = 3


@dataclass(frozen=True)
class Strips:
    """The strips of :func:`band_strips`.

    centre : (K,) strip centres (the unit of ξ)
    value : (K, ...) Σ v / Σ w over each strip (NaN below ``min_count`` points)
    value_se : (K, ...) standard error over the segments (NaN below two segments)
    count : (K,) points in each strip
    segment_value : (K, G, ...) the ratio in each segment (NaN where a
        segment holds fewer than :data:`MIN_PER_SEGMENT` of the strip's points)
    """

    centre: np.ndarray
    value: np.ndarray
    value_se: np.ndarray
    count: np.ndarray
    segment_value: np.ndarray


def segment_se(segment_value: np.ndarray) -> np.ndarray:
    """Standard error over axis 1 (the segments) of values with NaNs: the
    standard deviation (ddof 1) of the finite ones / √(their number); NaN
    below two.

    >>> segment_se(np.array([[1.0, 3.0, np.nan]])).round(12).tolist()
    [1.0]
    """
    ok = np.isfinite(segment_value)
    m = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(ok, segment_value, 0.0).sum(axis=1) / m
        var = np.where(ok, (segment_value - np.expand_dims(mean, 1)) ** 2, 0.0).sum(axis=1) / (m - 1)
        return np.where(m >= 2, np.sqrt(var / m), np.nan)


#: a point within this many bin widths below a bin edge counts as on it (in
#: the bin above): points put on edges by construction (a strip origin taken
#: from a point, a band centre a whole number of bins away) are binned as
#: exact arithmetic would, not by the rounding of ξ − origin
EDGE_TOL = 1e-9


def strip_index(xi: np.ndarray, origin: float, bin_width: float) -> np.ndarray:
    """The bin ⌊(ξ − origin)/h + :data:`EDGE_TOL`⌋ of each point (float; NaN
    for a NaN ξ): the binning rule of :func:`band_strips`.

    >>> strip_index(np.array([0.3 - 0.1, 0.25]), 0.1, 0.1).tolist()  # 0.2 − 0.1 is 0.1 − 3e-17
    [1.0, 1.0]
    """
    with np.errstate(invalid="ignore"):
        return np.floor((np.asarray(xi, dtype=float) - origin) / bin_width + EDGE_TOL)


def _window_sums(a: np.ndarray, window: int) -> np.ndarray:
    """Sums of ``window`` consecutive entries along axis 0 ("valid" length)."""
    if window == 1:
        return a
    ker = np.ones(window)
    flat = a.reshape(a.shape[0], -1)
    out = np.stack([np.convolve(flat[:, c], ker, "valid") for c in range(flat.shape[1])], -1)
    return out.reshape((out.shape[0],) + a.shape[1:])


def band_strips(xi: np.ndarray, values: np.ndarray, *, origin: float, bin_width: float, n_bins: int,
                window: int = 1, weights: np.ndarray | None = None, segment: np.ndarray | None = None,
                n_segments: int = 1, min_count: int = 0) -> Strips:
    """Strip means of ``values`` across a band (module text).

    ``xi`` (N,): the coordinate across the band (any length unit; NaN points
    are left out); ``values`` (N,) or (N, F...): the fields (extensive when
    ``weights`` are given: the strip value is Σ v / Σ w); ``origin``,
    ``bin_width`` (the unit of ξ) and ``n_bins``: the bins; ``window``: bins
    per strip (strips overlap when > 1); ``weights`` (N,) (None: 1);
    ``segment`` (N,) int in [0, ``n_segments``) (None: one segment);
    ``min_count``: strips with fewer points get NaN values.

    >>> s = band_strips(np.arange(6.0), np.arange(6.0), origin=0.0, bin_width=2.0, n_bins=3)
    >>> s.centre.tolist(), s.value.tolist(), s.count.tolist()
    ([1.0, 3.0, 5.0], [0.5, 2.5, 4.5], [2, 2, 2])
    """
    xi = np.asarray(xi, dtype=float)
    v = np.asarray(values, dtype=float)
    n = xi.shape[0]
    if v.shape[0] != n:
        raise ValueError(f"values.shape = {v.shape}; expected ({n}, ...)")
    if not (window >= 1 and n_bins >= window):
        raise ValueError(f"window = {window}, n_bins = {n_bins}; expected 1 <= window <= n_bins")
    flat = v.reshape(n, -1)
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    g = np.zeros(n, np.int64) if segment is None else np.asarray(segment, dtype=np.int64)
    k = strip_index(xi, origin, bin_width)
    sel = np.isfinite(k) & (k >= 0) & (k < n_bins)
    cell = k[sel].astype(np.int64) * n_segments + g[sel]
    size = n_bins * n_segments
    shape = (n_bins, n_segments)
    cnt = np.bincount(cell, minlength=size).reshape(shape)
    den = np.bincount(cell, weights=w[sel], minlength=size).reshape(shape)
    num = np.stack([np.bincount(cell, weights=flat[sel, c], minlength=size).reshape(shape)
                    for c in range(flat.shape[1])], -1)
    den, num = _window_sums(den, window), _window_sums(num, window)
    cnt = np.rint(_window_sums(cnt, window)).astype(np.int64)
    count = cnt.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = num.sum(axis=1) / den.sum(axis=1)[:, None]
        segv = np.where((cnt >= MIN_PER_SEGMENT)[..., None], num / den[..., None], np.nan)
    value = np.where((count >= min_count)[:, None], value, np.nan)
    strips = count.shape[0]
    tail = v.shape[1:]
    return Strips(centre=origin + (np.arange(strips) + 0.5 * window) * bin_width,
                  value=value.reshape((strips,) + tail),
                  value_se=segment_se(segv).reshape((strips,) + tail), count=count,
                  segment_value=segv.reshape((strips, n_segments) + tail))
