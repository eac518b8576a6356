"""The Cosserat fields across a shear band: DEM strips beside the model's profiles.

Coordinates.  A DEM band (:class:`compare.ShearBand` or its dict) has the
direction s = (cos β, sin β) and the normal n = (−sin β, cos β); every disk
gets ξ = x·n − ξ₀ and ζ = x·s from its centre in the snapshot the band was
scanned in (``band.k0``), so a disk keeps its strip over the interval
(Lagrangian strips, as :func:`compare.band_particles`).  Strips are
``strip`` mean diameters d wide, centred on ξ = 0, ±strip, …; the band's
length is cut into segments :data:`SEGMENT_LENGTH` d long, and every
``_se`` column is the standard error of the strip value over the segments
(spread of the segment values / √(segments)).  The model's profiles use the
model's band normal s_λ = (−sin θb, cos θb) of (3.5), the same convention.

Fields of a strip (DEM, interval k0 → k1; static fields at k1):

* u_t: mean displacement along s, minus its value in the centre strip,
  less the stretching along the band (a slope in ζ common to all strips,
  removed at the mean ζ) (m);
  gamma, omega: mean Falk & Langer shear strain and continuum rotation
  (:func:`compare.local_strain`); theta_p: mean disk rotation (rad,
  counter-clockwise); theta_rel = theta_p − omega.
* kappa = ∂θ_p/∂ξ (rad/m): slope of the least-squares line through the
  disks' (ξ, θ_p) within ±:data:`CURVATURE_HALF_WINDOW` d of the strip
  centre.  For disks spread uniformly in the window its bias is
  (h²/10) θ_p'''(ξ) to leading order (h the half-window): −5 % at the
  centre of θ_p = A tanh(ξ/w) with w = 2h.
* nu: 1 − Σπr²/ΣA_cell over the power cells of the strip's disks
  (:func:`compare.power_tessellation`); nu_true: 1 − ΣA_cov/ΣA_cell, the
  union of the disks in those cells (:attr:`compare.PowerCells.covered`).
* sigma_αβ = Σ_p Σ_c f_α l_β / Σ_p A_p (N/m), the cell-weighted mean of the
  particle stress of (1.1) (the cluster of a disk is its cell): f the force
  on disk p at contact c (boundary contacts included), l = x_c − x_p;
  sigma_anti = ½(σ12 − σ21).
* m_α = Σ_p Σ_c l_α m^c / Σ_p A_p (N), the couple stress of (1.2), with
  m^c = M^c + l×f the whole moment of contact c about the centre of p
  (M^c the rolling moment, counter-clockwise); m1_roll, m2_roll hold the
  rolling part Σ l_α M^c alone.

Reference point.  Lever and moment are both taken about the particle's own
centre.  Taken about a common point x₀ instead, the lever x_c − x₀ adds
(x_p − x₀)_α Σ_c m^c per disk, which vanishes for a disk in moment
equilibrium (Σ_c m^c = I ω̇ ≈ 0) only when m^c is the *whole* moment: with
the rolling moments alone it is (x_p − x₀)_α Σ_c M^c, origin-dependent.
The sign: m^c = +l×f = +R f^t for a disk, the moment about its centre;
(1.2)'s R e_βφ3 f_β n_φ is −R f^t (docs/ERRATA.md, (b)), so the paper's sign
of the force part is the opposite of ours; the rolling part agrees.  On a
hexagonal lattice of equal disks (radius R) with θ = κ·x, rolling springs
M = k(θ_j − θ_i) give m = √3 k κ, and the tangential forces that the
rotations induce, f^t = −k^t R(θ_i + θ_j), give a force part −√3 k^t R² κ
(the paper's sign: +√3 k^t R² κ, the R²k^t of its T); both tested.

Balances (tested): per disk Σ_c (M^c + l×f) = 0 gives
σ12 − σ21 = (1/A) Σ_p Σ_c M^c over any set of disks in equilibrium: the
rolling couples a strip exchanges with its neighbours; over the whole
specimen they cancel pairwise and the stress is symmetric.  In the
continuum the same balance reads ∂μ_β/∂x_β = σ12 − σ21.

Rolling moments.  dem's snapshots record them (contacts column ``mr``:
moment on i, −mr on j, N·m) and :func:`band_profiles` uses them; for runs
written before the column existed (``mr`` NaN) it falls back to
:func:`replay_rolling_moments`, an estimate from the snapshot sequence.

The model's profiles in the same columns: :func:`compare.model_band_profiles`
(compare/measures/_cosserat_model.py).  Like for like:
:func:`compare.cosserat_comparison`'s ``couple_stress`` (compare/pairing/_cosserat.py) puts the
DEM band's rolling modulus beside the model's (2.14) rolling modulus at the
DEM's own state (:func:`model_rolling_modulus`: its strain, ν, and N = Z),
both over one p d² (the DEM interior's p), with both rolling laws
(:func:`dem_rolling_law`, :func:`model_rolling_law`) and whether they are
one (:func:`same_rolling_law`); only then is the comparison a test of (2.14).

References: Lätzel, Luding & Herrmann (2000), Granular Matter 2, 123–135
(coarse-grained curvature and couple stress of a 2D shear cell); Kruyt
(2003), Int. J. Solids Struct. 40, 511–534 (discrete Cosserat statics);
Ehlers, Ramm, Diebels & d'Addetta (2003), Int. J. Solids Struct. 40,
6681–6702 (contact forces and couples to stress and couple stress).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

import dem

from ..sources._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ._contact_sums import contact_sums, recorded_rolling_moments
from ._strain import LocalStrain, _aligned, local_strain
from ._strips import SEGMENT_LENGTH, band_strips, segment_se, strip_index
from ._voids import interior_cells, power_tessellation

if TYPE_CHECKING:
    from ..sources._snapshot_cache import CachedRun
    from ._band import ShearBand
    from ._cosserat_model import RollingLaw

__all__ = ["CURVATURE_HALF_WINDOW", "PROFILE_HALF_WIDTH", "PROFILE_COLUMNS", "curvature_fit",
           "band_profiles", "cosserat_modulus", "affine_rolling_modulus", "rolling_moments",
           "replay_rolling_moments"]

#: mean diameters: half-width h of the window of the curvature fit
CURVATURE_HALF_WINDOW = 1.5
#: mean diameters: the profiles span ξ = ±this
PROFILE_HALF_WIDTH = 12.0
#: value columns of :func:`band_profiles` (each but xi_d, n_particles has a ``_se``)
PROFILE_COLUMNS = ("xi_d", "u_t", "gamma", "theta_p", "omega", "theta_rel", "kappa", "nu",
                   "nu_true", "sigma11", "sigma22", "sigma12", "sigma21", "sigma_anti",
                   "m1", "m2", "m1_roll", "m2_roll", "n_particles")


def curvature_fit(xi: np.ndarray, theta: np.ndarray, centres: ArrayLike, half_window: float,
                  group: ArrayLike | None = None, n_groups: int = 1
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """∂θ/∂ξ at ``centres``: slope of the least-squares line through the
    points (ξ, θ) with |ξ − centre| ≤ ``half_window`` (all in the same
    length unit; θ in rad → slope in rad per that unit).

    ``group`` (N,) int in [0, n_groups) splits the points (e.g. segments
    along the band): returns (slope (K,), slope per group (K, n_groups),
    points (K,)); a slope is nan with fewer than 3 points or no spread.
    Leading-order bias for points spread uniformly in the window:
    (h²/10) θ'''.

    >>> s, _, k = curvature_fit(np.linspace(-2, 2, 41), np.linspace(-2, 2, 41) ** 2, [0.0, 1.0], 0.5)
    >>> np.round(s, 12).tolist(), k.tolist()
    ([0.0, 2.0], [11, 11])
    """
    xi = np.asarray(xi, dtype=float)
    th = np.asarray(theta, dtype=float)
    g = np.zeros(xi.shape, np.int64) if group is None else np.asarray(group, dtype=np.int64)
    centres = np.asarray(centres, dtype=float)
    tot = np.full(centres.shape, np.nan)
    per = np.full(centres.shape + (n_groups,), np.nan)
    cnt = np.zeros(centres.shape, np.int64)
    for k, c in enumerate(centres):  # over strip centres, not particles
        sel = np.abs(xi - c) <= half_window
        s, t, gg = xi[sel] - c, th[sel], g[sel]
        sums = np.stack([np.bincount(gg, weights=w, minlength=n_groups)
                         for w in (np.ones_like(s), s, s * s, t, s * t)])
        cnt[k] = s.size
        tot[k] = _ls_slope(sums.sum(axis=1))
        per[k] = _ls_slope(sums)
    return tot, per, cnt


def _ls_slope(sums):
    """Slope from the sums (n, Σs, Σs², Σθ, Σsθ) (first axis); nan below 3
    points or without spread."""
    n, sx, sxx, sy, sxy = sums
    with np.errstate(invalid="ignore", divide="ignore"):
        var = sxx - sx * sx / np.where(n > 0, n, 1)
        slope = (sxy - sx * sy / np.where(n > 0, n, 1)) / var
    return np.where((n >= 3) & (var > 1e-12 * np.maximum(sxx, 1e-300)), slope, np.nan)


def _without_stretch(ut, zeta, strip, use, n_strips):
    """u_t less the stretching along the band: g (ζ − ⟨ζ⟩) with g the slope
    of u_t against ζ common to all strips (least squares with one offset per
    strip, over the ``use`` disks), so that strips covering different
    stretches of a finite band compare, and the segments differ only by noise."""
    k, z, v = strip[use], zeta[use], ut[use]
    cnt = np.maximum(np.bincount(k, minlength=n_strips), 1)
    zc = z - (np.bincount(k, z, n_strips) / cnt)[k]
    vc = v - (np.bincount(k, v, n_strips) / cnt)[k]
    szz = float(np.sum(zc * zc))
    g = float(np.sum(zc * vc)) / szz if szz > 0 else 0.0
    return ut - g * (zeta - float(np.mean(z)))


def _band_geometry(band):
    """(β rad, ξ₀ m, k0) of a ShearBand or its dict."""
    get: Callable[[str], Any] = band.get if isinstance(band, dict) else lambda k: getattr(band, k)
    return math.radians(float(get("beta_deg"))), float(get("xi0")), int(get("k0"))


def rolling_moments(run: dem.Run | CachedRun, k1: int, rolling: str | ArrayLike
                    ) -> tuple[np.ndarray, str]:
    """(moments on i of snapshot k1's contacts (C,), label) for ``rolling``:
    "replay" (the recorded ``mr`` column, else :func:`replay_rolling_moments`
    for the elastic_plastic law, zero without a rolling law, NaN for another
    law), "none" (zero) or an array (C,) of moments on i."""
    if not isinstance(rolling, str):
        return np.asarray(rolling, dtype=float), "given"
    if rolling not in ("replay", "none"):
        raise ValueError(f"rolling = {rolling!r}; expected 'replay', 'none' or an array of moments")
    s1 = run.snapshot(k1)
    if rolling == "none":
        return np.zeros(s1.n_contacts), "none"
    mr = recorded_rolling_moments(s1.contacts)
    if mr is not None:
        return mr, "recorded (contacts column mr)"
    if getattr(run.config, "rolling", "none") == "elastic_plastic":
        return replay_rolling_moments(run, k1), "replayed from the snapshots (estimate)"
    if getattr(run.config, "rolling", "none") == "none":
        return np.zeros(s1.n_contacts), "none (the run has no rolling resistance)"
    return (np.full(s1.n_contacts, np.nan),
            f"not available (rolling law {run.config.rolling!r}, not recorded, not replayable)")


def band_profiles(run: dem.Run | CachedRun, band: ShearBand | dict, k0: int, k1: int, *, strip: float = 1.0,
                  rolling: str | np.ndarray = "replay",
                  half_width: float = PROFILE_HALF_WIDTH,
                  exclude: float = DEFAULT_EXCLUDE,
                  strain: LocalStrain | None = None) -> pd.DataFrame:
    """Profiles of the Cosserat fields across a DEM band (module text).

    ``run``: a :class:`dem.Run` (``snapshot(k)``, ``config.radius``);
    ``band``: :class:`compare.ShearBand` or its dict (``beta_deg``, ``xi0``,
    ``k0``: the snapshot the band was scanned in); kinematic fields over
    snapshots ``k0`` → ``k1``, static ones at ``k1``; ``strip``: strip width
    in mean diameters d = 2 radius; ``rolling``: the rolling moments of
    the contacts of snapshot ``k1``: "replay" (the snapshot's ``mr`` column
    where recorded, else :func:`replay_rolling_moments` for the
    elastic_plastic law, zero without rolling resistance, NaN for a rolling
    law that cannot be replayed), "none" (zero), or an array (C,) of moments
    on i (N·m);
    ``half_width``: the profile spans ξ = ±half_width d; ``exclude``: the
    boundary layer of :func:`compare.region_mask` left out (mean diameters);
    ``strain``: the disks' :func:`compare.local_strain` from k0 to k1 (d,
    the default neighbourhood; the first of :func:`compare.snapshot_strain`)
    when the caller has it already, else computed here.

    Returns a DataFrame of :data:`PROFILE_COLUMNS` and their ``_se``, one
    row per strip (xi_d: strip centre in d); ``attrs`` hold the band, the
    interval, d, the strip and window widths and ``rolling`` (which moments).
    """
    if not strip > 0:
        raise ValueError(f"strip = {strip!r}; expected > 0 (mean particle diameters)")
    beta, xi0, kref = _band_geometry(band)
    nrm = np.array([-math.sin(beta), math.cos(beta)])
    sdir = np.array([math.cos(beta), math.sin(beta)])
    d = 2.0 * float(run.config.radius)
    s0, s1, sref = run.snapshot(k0), run.snapshot(k1), run.snapshot(kref)
    x0, x1, a0, a1 = _aligned(s0, s1)
    ids0 = s0.particles["id"].to_numpy()
    P1 = s1.particles
    rows1 = ids_to_index(P1["id"].to_numpy(), ids0, "snapshot k1")   # s0 row -> s1 row
    Pr = sref.particles
    xr = Pr[["x", "y"]].to_numpy(dtype=float)[ids_to_index(Pr["id"].to_numpy(), ids0, "snapshot band.k0")]
    xi = xr @ nrm - xi0
    zeta = xr @ sdir
    ls = local_strain(x0, x1, d) if strain is None else strain
    if ls.gamma.shape != (len(x0),):
        raise ValueError(f"strain of {ls.gamma.size} disks; snapshot {k0} has {len(x0)}")
    r = P1["r"].to_numpy(dtype=float)[rows1]
    cells = power_tessellation(P1[["x", "y"]].to_numpy(dtype=float), P1["r"].to_numpy(dtype=float))
    area = cells.area[rows1]
    moments, how = rolling_moments(run, k1, rolling)
    sums = contact_sums(s1, moments)
    use = (region_mask(s1, exclude=exclude)[rows1] & cells.bounded[rows1]
           & np.isfinite(ls.gamma) & (np.abs(xi) <= (half_width + 0.5 * strip) * d))
    kmax = int(math.floor(half_width / strip + 1e-9))
    centres = np.arange(-kmax, kmax + 1) * strip
    origin, h = -(kmax + 0.5) * strip * d, strip * d  # strips centred on ξ = 0, ±strip, …
    si = strip_index(xi, origin, h)
    use &= (si >= 0) & (si < centres.size)
    si = np.where(use, si, 0).astype(np.int64)
    seg = np.floor((zeta - zeta[use].min()) / (SEGMENT_LENGTH * d)).astype(np.int64) if use.any() \
        else np.zeros(xi.shape, np.int64)
    n_segs = int(seg[use].max()) + 1 if use.any() else 1
    theta = a1 - a0
    K, u = centres.size, use
    ut = _without_stretch((x1 - x0) @ sdir, zeta, si, u, K)
    kin = np.column_stack([ut, ls.gamma, theta, ls.omega, theta - ls.omega])
    grid = {"origin": origin, "bin_width": h, "n_bins": K, "segment": seg[u], "n_segments": n_segs}
    ks = band_strips(xi[u], kin[u], **grid)
    kv, kse, cnt = ks.value, ks.value_se, ks.count
    st_num = np.concatenate([sums.stress_area.reshape(-1, 4)[rows1],
                             sums.couple_roll[rows1] + sums.couple_force[rows1],
                             sums.couple_roll[rows1], (area - math.pi * r * r)[:, None]], axis=1)
    st_num = np.column_stack([st_num, 0.5 * (st_num[:, 1] - st_num[:, 2]),  # ½(σ12 − σ21)
                              area - cells.covered[rows1]])
    ss = band_strips(xi[u], st_num[u], weights=area[u], **grid)
    sv, sse = ss.value, ss.value_se
    kap, kap_seg, _ = curvature_fit(xi[u], theta[u], centres * d, CURVATURE_HALF_WINDOW * d,
                                    seg[u], n_segs)
    out = {"xi_d": centres}
    names = ("u_t", "gamma", "theta_p", "omega", "theta_rel")
    centre_ut = kv[kmax, 0]
    for c, name in enumerate(names):
        out[name] = kv[:, c] - (centre_ut if name == "u_t" else 0.0)
        out[name + "_se"] = kse[:, c]
    out["kappa"], out["kappa_se"] = kap, segment_se(kap_seg)
    out["nu"], out["nu_se"] = sv[:, 8], sse[:, 8]
    out["nu_true"], out["nu_true_se"] = sv[:, 10], sse[:, 10]
    for c, name in enumerate(("sigma11", "sigma12", "sigma21", "sigma22")):
        out[name], out[name + "_se"] = sv[:, c], sse[:, c]
    out["sigma_anti"], out["sigma_anti_se"] = sv[:, 9], sse[:, 9]
    for c, name in enumerate(("m1", "m2", "m1_roll", "m2_roll")):
        out[name], out[name + "_se"] = sv[:, 4 + c], sse[:, 4 + c]
    out["n_particles"] = cnt
    cols = [c for name in PROFILE_COLUMNS for c in (name, name + "_se")
            if c in out and not c.startswith(("xi_d_", "n_particles_"))]
    df = pd.DataFrame(out)[cols]
    df.attrs.update({"beta_deg": math.degrees(beta), "xi0": xi0, "band_k0": kref, "k0": int(k0),
                     "k1": int(k1), "d": d, "strip_d": float(strip),
                     "curvature_half_window_d": CURVATURE_HALF_WINDOW,
                     "segment_length_d": SEGMENT_LENGTH, "n_segments": n_segs,
                     "rolling": how})
    return df


def affine_rolling_modulus(snapshot: dem.Snapshot, mask: np.ndarray, normal: np.ndarray,
                           law: RollingLaw) -> float:
    """The rolling modulus of the DEM's own contact network under an affine
    rotation field (N·m): every disk turned by θ = κ x·s (s the unit
    ``normal``), so that the rolling spring of a compressive disk–disk
    contact carries M = k κ (x_j − x_i)·s on i (k = the ``law``'s k_GS on a
    sliding contact, k_MS otherwise; :func:`dem_rolling_law`; no cap), and
    B = s·m/κ with m the couple stress Σ_p Σ_c l M / Σ_p A_p of the strips
    (:func:`compare.measures._contact_sums.contact_sums`) over the interior
    cells of ``mask``.  A uniform-rotation (Voigt) estimate on the real
    packing: the measured B over it is the band's rotational affinity.
    Hexagonal lattice of equal disks: √3 k."""
    P, C = snapshot.particles, snapshot.contacts
    ids = P["id"].to_numpy()
    xy = P[["x", "y"]].to_numpy(dtype=float)
    s = np.asarray(normal, dtype=float)
    pair = (C["kind"].to_numpy() == "particle") & (C["fn"].to_numpy(dtype=float) < 0)
    moment = np.zeros(len(C))
    ii = ids_to_index(ids, C["i"].to_numpy()[pair], "contacts.i")
    jj = ids_to_index(ids, C["j"].to_numpy()[pair], "contacts.j")
    sliding = np.isin(C["mode"].to_numpy()[pair].astype(str), ("GS+", "GS-"))
    k = np.where(sliding, law.k_gs, law.k_ms)
    moment[pair] = k * ((xy[jj] - xy[ii]) @ s)
    sums = contact_sums(snapshot, moment)
    cells, use = interior_cells(snapshot, mask)
    return float(s @ sums.couple_roll[use].sum(axis=0)) / float(cells.area[use].sum())


def cosserat_modulus(profiles: pd.DataFrame, beta_deg: float, *, part: str = "total",
                     max_xi_d: float | None = None) -> tuple[float, float]:
    """Couple stress across the band against curvature: B = Σ m_n κ / Σ κ²
    (least squares through the origin over the strips, m_n = m·n with
    n = (−sin β, cos β)), N·m, and its standard error from the residuals.
    ``part``: "total" (m1, m2) or "roll" (m1_roll, m2_roll); ``max_xi_d``:
    only strips with |xi_d| ≤ this."""
    cols = {"total": ("m1", "m2"), "roll": ("m1_roll", "m2_roll")}
    if part not in cols:
        raise ValueError(f"part = {part!r}; expected one of {sorted(cols)}")
    b = math.radians(beta_deg)
    mn = -math.sin(b) * profiles[cols[part][0]].to_numpy() + math.cos(b) * profiles[cols[part][1]].to_numpy()
    k = profiles["kappa"].to_numpy()
    ok = np.isfinite(mn) & np.isfinite(k)
    if max_xi_d is not None:
        ok &= np.abs(profiles["xi_d"].to_numpy()) <= max_xi_d
    mn, k = mn[ok], k[ok]
    skk = float(np.sum(k * k))
    if mn.size < 2 or skk == 0.0:
        return float("nan"), float("nan")
    B = float(np.sum(mn * k) / skk)
    res = mn - B * k
    return B, float(math.sqrt(np.sum(res * res) / (mn.size - 1) / skk))


def replay_rolling_moments(run: dem.Run | CachedRun, k1: int, *, k_start: int = 0) -> np.ndarray:
    """Estimated rolling moment (on i, N·m) of every contact row of snapshot
    ``k1``, replaying the elastic-perfectly-plastic springs of dem's
    ``rolling = "elastic_plastic"`` law on the snapshots ``k_start`` … ``k1``:
    M ← clamp(M + k_r Δ(θ_j − θ_i), ±η R_eff |f_n|), R_eff = r_i r_j/(r_i + r_j),
    a spring starting at 0 at ``k_start`` and whenever its pair was not in
    contact at the previous snapshot; boundary contacts 0.

    An estimate, not the run's moments: it is exact only if within every
    snapshot interval each pair stays in contact and its relative rotation
    is monotonic, and it leaves out the viscous part.  The per-disk balance
    Σ_c M^c = −Σ_c l×f (quasi-static) tests it (:func:`contact_sums`).
    A run without rolling resistance gives zeros.
    """
    cfg = run.config
    if getattr(cfg, "rolling", "none") != "elastic_plastic":
        return np.zeros(run.snapshot(k1).n_contacts)
    kr, eta = float(cfg.rolling_stiffness_resolved), float(cfg.rolling_eta)
    keys = np.zeros(0, np.int64)
    m = np.zeros(0)
    prev_angle = None
    for k in range(int(k_start), int(k1) + 1):  # over snapshots, vectorised over contacts
        s = run.snapshot(k)
        P, C = s.particles, s.contacts
        ids = P["id"].to_numpy()
        n_id = int(ids.max()) + 1
        angle = np.zeros(n_id)
        angle[ids] = P["theta_p"].to_numpy(dtype=float)
        radius = np.zeros(n_id)
        radius[ids] = P["r"].to_numpy(dtype=float)
        pp = C["j"].to_numpy() >= 0
        i, j = C["i"].to_numpy()[pp], C["j"].to_numpy()[pp]
        key = i * n_id + j
        old = np.zeros(key.shape)
        if keys.size:
            pos = np.minimum(np.searchsorted(keys, key), keys.size - 1)
            old = np.where(keys[pos] == key, m[pos], 0.0)
        rel = 0.0 if prev_angle is None else (angle[j] - prev_angle[j]) - (angle[i] - prev_angle[i])
        cap = eta * radius[i] * radius[j] / (radius[i] + radius[j]) * np.abs(np.minimum(C["fn"].to_numpy()[pp], 0.0))
        new = np.clip(old + kr * rel, -cap, cap)
        order = np.argsort(key)
        keys, m = key[order], new[order]
        prev_angle = angle
    out = np.zeros(len(C))
    out[pp] = new
    return out
