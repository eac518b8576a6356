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

Like for like.  :func:`cosserat_comparison`'s ``couple_stress`` puts the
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
from dataclasses import replace

import numpy as np
import pandas as pd

import continuum
import dem
from continuum import EPS, coefficients, mode_regions

from ..sources._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ..sources._samples import dem_sample
from ._contact_sums import contact_sums, recorded_rolling_moments
from ._fabric import fabric
from ._strain import _aligned, local_strain, region_strain, shear_strain
from ._stress import love_weber
from ._voids import interior_cells, power_tessellation, void_fraction

__all__ = ["CURVATURE_HALF_WINDOW", "SEGMENT_LENGTH", "PROFILE_HALF_WIDTH", "PROFILE_COLUMNS",
           "curvature_fit", "band_profiles",
           "model_band_profiles", "cosserat_modulus", "model_cosserat_modulus",
           "model_rolling_modulus", "dem_rolling_law", "model_rolling_law", "same_rolling_law",
           "replay_rolling_moments", "cosserat_comparison", "summary_line", "couple_stress_line",
           "like_for_like_label",
           "plot_band_profiles"]

#: mean diameters: half-width h of the window of the curvature fit
CURVATURE_HALF_WINDOW = 1.5
#: mean diameters: length of the along-band segments of the standard errors
SEGMENT_LENGTH = 10.0
#: mean diameters: the profiles span ξ = ±this
PROFILE_HALF_WIDTH = 12.0
#: value columns of :func:`band_profiles` (each but xi_d, n_particles has a ``_se``)
PROFILE_COLUMNS = ("xi_d", "u_t", "gamma", "theta_p", "omega", "theta_rel", "kappa", "nu",
                   "nu_true", "sigma11", "sigma22", "sigma12", "sigma21", "sigma_anti",
                   "m1", "m2", "m1_roll", "m2_roll", "n_particles")
_MIN_PER_SEGMENT = 3  # disks of a strip in a segment for the segment to count


def curvature_fit(xi, theta, centres, half_window, group=None, n_groups: int = 1):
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


def _strip_ratio(strip, seg, num, den, n_strips, n_segs):
    """Σnum/Σden per strip (over all segments) and its standard error over the
    segments with at least :data:`_MIN_PER_SEGMENT` disks; ``num`` (N, ...)."""
    flat = num.reshape(num.shape[0], -1)
    cell = strip * n_segs + seg
    size = n_strips * n_segs
    cnt = np.bincount(cell, minlength=size).reshape(n_strips, n_segs)
    d = np.bincount(cell, weights=den, minlength=size).reshape(n_strips, n_segs)
    s = np.stack([np.bincount(cell, weights=flat[:, c], minlength=size).reshape(n_strips, n_segs)
                  for c in range(flat.shape[1])], -1)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = s.sum(axis=1) / d.sum(axis=1)[:, None]
        segv = np.where((cnt >= _MIN_PER_SEGMENT)[..., None], s / d[..., None], np.nan)
    return (value.reshape((n_strips,) + num.shape[1:]),
            _segment_se(segv).reshape((n_strips,) + num.shape[1:]), cnt.sum(axis=1))


def _segment_se(segv):
    """Standard error over the segment axis (1) of values with nans: the
    standard deviation (ddof 1) of the finite ones / √(their number); nan
    below 2."""
    ok = np.isfinite(segv)
    m = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(ok, segv, 0.0).sum(axis=1) / m
        var = np.where(ok, (segv - np.expand_dims(mean, 1)) ** 2, 0.0).sum(axis=1) / (m - 1)
        return np.where(m >= 2, np.sqrt(var / m), np.nan)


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
    get = band.get if isinstance(band, dict) else lambda k: getattr(band, k)
    return math.radians(float(get("beta_deg"))), float(get("xi0")), int(get("k0"))


def _rolling_moments(run, k1: int, rolling):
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


def band_profiles(run, band, k0: int, k1: int, *, strip: float = 1.0, rolling="replay",
                  half_width: float = PROFILE_HALF_WIDTH,
                  exclude: float = DEFAULT_EXCLUDE) -> pd.DataFrame:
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
    boundary layer of :func:`compare.region_mask` left out (mean diameters).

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
    ls = local_strain(x0, x1, d)
    r = P1["r"].to_numpy(dtype=float)[rows1]
    cells = power_tessellation(P1[["x", "y"]].to_numpy(dtype=float), P1["r"].to_numpy(dtype=float))
    area = cells.area[rows1]
    moments, how = _rolling_moments(run, k1, rolling)
    sums = contact_sums(s1, moments)
    use = (region_mask(s1, exclude=exclude)[rows1] & cells.bounded[rows1]
           & np.isfinite(ls.gamma) & (np.abs(xi) <= (half_width + 0.5 * strip) * d))
    kmax = int(math.floor(half_width / strip + 1e-9))
    centres = np.arange(-kmax, kmax + 1) * strip
    si = np.rint(xi / (strip * d)).astype(np.int64) + kmax
    use &= (si >= 0) & (si < centres.size)
    seg = np.floor((zeta - zeta[use].min()) / (SEGMENT_LENGTH * d)).astype(np.int64) if use.any() \
        else np.zeros(xi.shape, np.int64)
    n_segs = int(seg[use].max()) + 1 if use.any() else 1
    theta = a1 - a0
    K, u = centres.size, use
    ut = _without_stretch((x1 - x0) @ sdir, zeta, si, u, K)
    kin = np.column_stack([ut, ls.gamma, theta, ls.omega, theta - ls.omega])
    kv, kse, cnt = _strip_ratio(si[u], seg[u], kin[u], np.ones(int(u.sum())), K, n_segs)
    st_num = np.concatenate([sums.stress_area.reshape(-1, 4)[rows1],
                             sums.couple_roll[rows1] + sums.couple_force[rows1],
                             sums.couple_roll[rows1], (area - math.pi * r * r)[:, None]], axis=1)
    st_num = np.column_stack([st_num, 0.5 * (st_num[:, 1] - st_num[:, 2]),  # ½(σ12 − σ21)
                              area - cells.covered[rows1]])
    sv, sse, _ = _strip_ratio(si[u], seg[u], st_num[u], area[u], K, n_segs)
    kap, kap_seg, _ = curvature_fit(xi[u], theta[u], centres * d, CURVATURE_HALF_WINDOW * d,
                                    seg[u], n_segs)
    out = {"xi_d": centres}
    names = ("u_t", "gamma", "theta_p", "omega", "theta_rel")
    centre_ut = kv[kmax, 0]
    for c, name in enumerate(names):
        out[name] = kv[:, c] - (centre_ut if name == "u_t" else 0.0)
        out[name + "_se"] = kse[:, c]
    out["kappa"], out["kappa_se"] = kap, _segment_se(kap_seg)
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


# ----------------------------------------------------------------------------
# the model's profiles
# ----------------------------------------------------------------------------

def _model_states(result, increment):
    """(params, profile rows, ε (Y,2,2), κ (Y,2), ν (Y,), H − H_bif (Y,2,2), s_λ)
    of the model's band profile at ``increment`` (the last one if None)."""
    params = result.params
    prof = result.profiles
    if not len(prof):
        raise ValueError("the model result has no band profiles (no band stage)")
    inc = int(prof["increment"].max()) if increment is None else int(increment)
    p = prof[prof["increment"] == inc]
    if not len(p):
        raise ValueError(f"increment = {inc}; the profiles have {sorted(prof['increment'].unique())}")
    th_b = math.radians(float(result.bifurcation["band_angle_deg"]))
    sn, eb = continuum.band_normal(th_b), continuum.band_direction(th_b)
    b0 = result.band.iloc[0]
    eps0 = np.array([[b0["eps11"], b0["eps12"]], [b0["eps21"], b0["eps22"]]], dtype=float)
    dU = p["shear_strain"].to_numpy()[:, None] * eb + p["normal_strain"].to_numpy()[:, None] * sn
    dH = dU[:, :, None] * sn[None, None, :]
    eps = eps0 + dH + EPS * p["theta_p"].to_numpy()[:, None, None]
    kap = p["kappa"].to_numpy()[:, None] * sn
    return params, p, eps, kap, p["nu"].to_numpy(dtype=float), dH, sn


def _t_roll(params, reg):
    """The rolling part of the Appendix's T on regions ``reg``: T less its
    R²k^t term (T is linear in k_GS, k_MS and R²k^t on given regions)."""
    full = coefficients(params, reg.bounds, reg.modes).T
    return full - coefficients(replace(params, k_gs=0.0, k_ms=0.0), reg.bounds, reg.modes).T


def model_band_profiles(result, increment: int | None = None) -> pd.DataFrame:
    """The model's band profile (continuum's band stage) in the columns of
    :func:`band_profiles` (``_se`` nan, n_particles nan), at ``increment``
    (default: the last stored, the model's stage 3).

    The state on the y-grid is rebuilt from the profile: H = H_bif + u'⊗s_λ
    with u' = (shear_strain) e_b + (normal_strain) s_λ, ε = H + e ω,
    κ = s_λ ω' (continuum/_biaxial.py), with H_bif the first band row's
    strain; σ and μ are continuum's (2.13)–(2.14) (closed form, with the
    E3 terms); the rolling part of μ is a(ν) T_roll κ with T_roll the T of
    the Appendix without its R²k^t term.  gamma is :func:`compare.shear_strain`
    of sym(u'⊗s_λ) (½√(Γ² + δ²)), omega the continuum rotation ½(H21 − H12)
    of u'⊗s_λ, theta_p the model's rotation ω, kappa its ω'.
    """
    params, p, eps, kap, nu, dH, sn = _model_states(result, increment)
    st = continuum.stress(params, eps, kap, nu)
    reg = mode_regions(params, eps, kap)
    t_roll = _t_roll(params, reg)
    a = continuum.coordination_law(params).a(nu)
    m_roll = a[:, None] * np.einsum("yap,yp->ya", t_roll, kap)
    sym = 0.5 * (dH + np.swapaxes(dH, 1, 2))
    omega = 0.5 * (dH[:, 1, 0] - dH[:, 0, 1])
    theta = p["theta_p"].to_numpy(dtype=float)
    out = {"xi_d": p["y_d"].to_numpy(dtype=float), "u_t": p["u_t"].to_numpy(dtype=float),
           "gamma": shear_strain(sym), "theta_p": theta, "omega": omega,
           "theta_rel": theta - omega, "kappa": p["kappa"].to_numpy(dtype=float), "nu": nu,
           "nu_true": nu,
           "sigma11": st.sigma[:, 0, 0], "sigma22": st.sigma[:, 1, 1],
           "sigma12": st.sigma[:, 0, 1], "sigma21": st.sigma[:, 1, 0],
           "sigma_anti": 0.5 * (st.sigma[:, 0, 1] - st.sigma[:, 1, 0]),
           "m1": st.couple[:, 0], "m2": st.couple[:, 1],
           "m1_roll": m_roll[:, 0], "m2_roll": m_roll[:, 1]}
    df = pd.DataFrame({c: (out[c] if c in out else np.full(len(p), np.nan))
                       for name in PROFILE_COLUMNS for c in (name, name + "_se")
                       if not c.startswith(("xi_d_", "n_particles_"))})
    df.attrs.update({"beta_deg": math.degrees(math.atan2(-sn[0], sn[1])),
                     "increment": int(p["increment"].iloc[0]), "shear": float(p["shear"].iloc[0]),
                     "d": 2.0 * params.R})
    return df


def model_cosserat_modulus(result, increment: int | None = None) -> dict:
    """The model's (2.14) modulus across its band at the band centre of
    ``increment`` (default the last profile): B = a(ν) s_λ·T·s_λ (N·m), and
    its rolling part (k_MS, k_GS only, without the R²k^t term of T)."""
    params, p, eps, kap, nu, _, sn = _model_states(result, increment)
    c = int(np.argmin(np.abs(p["y"].to_numpy())))
    reg = mode_regions(params, eps[c], kap[c])
    a = float(continuum.coordination_law(params).a(nu[c]))
    full = coefficients(params, reg.bounds, reg.modes).T
    roll = _t_roll(params, reg)
    return {"modulus": a * float(sn @ full @ sn), "modulus_roll": a * float(sn @ roll @ sn),
            "nu": float(nu[c]), "increment": int(p["increment"].iloc[0])}


def model_rolling_modulus(params, eps, nu: float, normal, coordination: float | None = None) -> float:
    """The model's rolling modulus B_roll = a(ν) s·T_roll·s of (2.14) (N·m)
    at strain ``eps`` (2, 2), κ = 0, void ratio ``nu`` along the unit
    ``normal`` s (a band normal): T_roll the Appendix's T without its R²k^t
    term (:func:`_t_roll`, k_MS on the microslip and k_GS on the gross-slip
    directions of (2.11)–(2.12)), a(ν) = (1 − ν) N/(2πR) of (2.15) with
    N = N(ν) of the parameters' law ((2.16) or the jamming law,
    :func:`continuum.coordination_law`), or N = ``coordination`` (e.g. a
    DEM's Z) when given.
    Isotropic and all in microslip: (1 − ν) N k_MS/π."""
    reg = continuum.regions(params, eps, np.zeros(2))
    law = continuum.coordination_law(params)
    a = float(law.a(nu))
    if coordination is not None:
        a *= float(coordination) / float(law.n(nu))
    s = np.asarray(normal, dtype=float)
    return a * float(s @ _t_roll(params, reg) @ s)


def affine_rolling_modulus(snapshot, mask, normal, law: dict) -> float:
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
    k = np.where(sliding, law["k_gs"], law["k_ms"])
    moment[pair] = k * ((xy[jj] - xy[ii]) @ s)
    sums = contact_sums(snapshot, moment)
    cells, use = interior_cells(snapshot, mask)
    return float(s @ sums.couple_roll[use].sum(axis=0)) / float(cells.area[use].sum())


def dem_rolling_law(config) -> dict:
    """The DEM's rolling law (a :class:`dem.BiaxialConfig`, docs/dem.md) as
    ``{"law", "k_ms", "k_gs", "eta"}``: k in N·m/rad on a sticking
    (``k_ms``) and a sliding (``k_gs``) contact, ``eta`` the cap
    η R_eff |f_n| (None: uncapped).  ``none``: 0, 0; ``elastic_plastic``:
    one spring k_r whatever the contact does, always capped; ``ms_gs``:
    the model's (2.11)–(2.12), uncapped; ``ms_gs_capped``: capped.  The
    viscous rolling damping is left out (no moment at quasi-static rates)."""
    law = getattr(config, "rolling", "none")
    if law == "none":
        return {"law": law, "k_ms": 0.0, "k_gs": 0.0, "eta": None}
    if law == "elastic_plastic":
        k = float(config.rolling_stiffness_resolved)
        return {"law": law, "k_ms": k, "k_gs": k, "eta": float(config.rolling_eta)}
    if law in ("ms_gs", "ms_gs_capped"):
        return {"law": law, "k_ms": float(config.k_ms), "k_gs": float(config.k_gs),
                "eta": float(config.rolling_eta) if law == "ms_gs_capped" else None}
    raise ValueError(f"rolling = {law!r}; expected none, elastic_plastic, ms_gs or ms_gs_capped")


def model_rolling_law(params) -> dict:
    """The model's rolling law (2.11)–(2.12) in the form of :func:`dem_rolling_law`:
    ``ms_gs`` with its k_MS, k_GS (N·m), uncapped."""
    return {"law": "ms_gs", "k_ms": float(params.k_ms), "k_gs": float(params.k_gs), "eta": None}


def same_rolling_law(a: dict, b: dict, rtol: float = 1e-9) -> bool:
    """Whether two rolling laws (:func:`dem_rolling_law`) are one: the same
    law, no cap on either, k_ms and k_gs equal within ``rtol`` relative."""
    return (a["law"] == b["law"] and a["eta"] is None and b["eta"] is None
            and all(math.isclose(a[k], b[k], rel_tol=rtol, abs_tol=0.0) for k in ("k_ms", "k_gs")))


def _couple_stress(dem_run, params, dem_df, k1: int, band_roll=None) -> dict:
    """The couple stress like for like: the DEM band's rolling modulus and the
    model's (2.14) expectation at the DEM's own state at snapshot ``k1``,
    over one p d² (the DEM interior's p at k1, d the DEM's mean diameter).

    The DEM's state: the interior region's best-fit strain from snapshot 0
    (:func:`compare.region_strain`, symmetric part, as the path comparison),
    κ = 0, its ν (:func:`compare.void_fraction`) and Z (active contacts,
    :func:`compare.fabric`) at k1.  The model's expectation three ways:
    with N = Z (``at_z``: the DEM's active contacts, on which the model's
    own contact loss at that strain then acts a second time), with N such
    that the model's active contacts equal the DEM's Z (``at_active_z``:
    N = Z / the model's contact fraction) and with N(ν) (``at_n``).  Beside
    the DEM band's measured B_roll, :func:`affine_rolling_modulus` of the
    DEM's own network at k1 (interior region) and their ratio, the band's
    rotational affinity.  ``band_roll``: the model's (2.14) rolling modulus
    at its own band centre (N·m), when it has a band stage."""
    s0, s1 = dem_run.snapshot(0), dem_run.snapshot(k1)
    H = region_strain(s0, s1, region_mask(s0))
    eps = 0.5 * (H + H.T)
    sample = dem_sample(s1)
    nu, z = float(void_fraction(sample).nu), float(fabric(sample).Z)
    p = love_weber(s1, region_mask(s1)).p
    d = float(dem_df.attrs["d"])
    pd2 = p * d * d

    def over(x):
        return x / pd2 if pd2 > 0 else float("nan")

    beta_deg = float(dem_df.attrs["beta_deg"])
    normal = np.array([-math.sin(math.radians(beta_deg)), math.cos(math.radians(beta_deg))])
    b, b_se = cosserat_modulus(dem_df, beta_deg, part="roll")
    at_z = model_rolling_modulus(params, eps, nu, normal, coordination=z)
    at_n = model_rolling_modulus(params, eps, nu, normal)
    # the directions the model keeps in contact at that strain (Φ-weighted)
    law = continuum.coordination_law(params)
    active = float(continuum.stress(params, eps, np.zeros(2)).n_active / law.n(params.nu0))
    at_active = model_rolling_modulus(params, eps, nu, normal, coordination=z / active)
    dem_law, model_law = dem_rolling_law(dem_run.config), model_rolling_law(params)
    affine = affine_rolling_modulus(s1, region_mask(s1), normal, dem_law)
    model = {"modulus_roll_at_z": at_z, "modulus_roll_at_n": at_n,
             "modulus_roll_at_z_over_p_d2": over(at_z), "modulus_roll_at_n_over_p_d2": over(at_n),
             "modulus_roll_at_active_z": at_active,
             "modulus_roll_at_active_z_over_p_d2": over(at_active),
             "contact_fraction": active, "rolling_law": model_law}
    if band_roll is not None:
        model.update({"modulus_roll_band": band_roll, "modulus_roll_band_over_p_d2": over(band_roll)})
    return {"k1": int(k1), "p": p, "d": d, "p_d2": pd2,
            "eps": [[float(v) for v in row] for row in eps], "nu": nu, "Z": z,
            "N_nu": float(law.n(nu)), "nu_in_range": not bool(law.out_of_range(nu)),
            "band_normal": normal.tolist(),
            "dem": {"modulus_roll": b, "modulus_roll_se": b_se, "modulus_roll_over_p_d2": over(b),
                    "modulus_roll_over_p_d2_se": over(b_se), "rolling_law": dem_law,
                    "modulus_roll_affine": affine, "modulus_roll_affine_over_p_d2": over(affine),
                    "rotational_affinity": b / affine if affine else float("nan"),
                    "rotational_affinity_se": b_se / affine if affine else float("nan")},
            "model": model, "like_for_like": same_rolling_law(dem_law, model_law)}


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


def replay_rolling_moments(run, k1: int, *, k_start: int = 0) -> np.ndarray:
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


def _fwhm(xi, v):
    """Full width at half maximum (units of xi) of |v − v_far| about the
    extremum nearest ξ = 0, v_far the mean of the two outermost finite values;
    nan if a half level is not crossed."""
    ok = np.isfinite(v)
    xi, v = np.asarray(xi)[ok], np.asarray(v)[ok]
    if v.size < 5:
        return float("nan")
    w = np.abs(v - 0.5 * (v[0] + v[-1]))
    c = int(np.argmax(np.where(np.abs(xi) <= 3.0 * np.min(np.abs(np.diff(xi))) + np.min(np.abs(xi)),
                               w, -np.inf)))
    half = 0.5 * w[c]
    edges = []
    for step in (-1, 1):
        k = c
        while 0 <= k + step < w.size and w[k + step] > half:
            k += step
        if not 0 <= k + step < w.size:
            return float("nan")
        a, b = w[k], w[k + step]
        edges.append(xi[k] + (xi[k + step] - xi[k]) * (a - half) / (a - b))
    return float(abs(edges[1] - edges[0]))


def _side_summary(df, beta_deg):
    """Centre values, shear sense, rotation widths and the measured modulus of
    one side's profiles."""
    c = int(np.argmin(np.abs(df["xi_d"].to_numpy())))
    ut = df["u_t"].to_numpy()
    fin = np.flatnonzero(np.isfinite(ut))
    sense = float(np.sign(ut[fin[-1]] - ut[fin[0]])) if fin.size >= 2 else float("nan")
    p = -0.5 * float(df["sigma11"].iloc[c] + df["sigma22"].iloc[c])
    d = float(df.attrs["d"])
    B, Bse = cosserat_modulus(df, beta_deg)
    Br, Brse = cosserat_modulus(df, beta_deg, part="roll")
    return {"beta_deg": float(beta_deg), "shear_sense": sense,
            "theta_p_centre": float(df["theta_p"].iloc[c]), "omega_centre": float(df["omega"].iloc[c]),
            "theta_p_centre_se": float(df["theta_p_se"].iloc[c]),
            "omega_centre_se": float(df["omega_se"].iloc[c]),
            "theta_rel_centre": float(df["theta_rel"].iloc[c]),
            "kappa_max_abs": float(np.nanmax(np.abs(df["kappa"]))),
            "sigma_anti_max_abs": float(np.nanmax(np.abs(df["sigma_anti"]))),
            "pressure_centre": p,
            "theta_p_fwhm_d": _fwhm(df["xi_d"].to_numpy(), df["theta_p"].to_numpy()),
            "gamma_fwhm_d": _fwhm(df["xi_d"].to_numpy(), df["gamma"].to_numpy()),
            "modulus": B, "modulus_se": Bse, "modulus_roll": Br, "modulus_roll_se": Brse,
            "p_d2": p * d * d,
            "modulus_over_p_d2": B / (p * d * d) if p > 0 else float("nan"),
            "modulus_roll_over_p_d2": Br / (p * d * d) if p > 0 else float("nan")}


def cosserat_comparison(dem_run, model, band, k0: int, k1: int, *, strip: float = 1.0,
                        rolling: str = "replay") -> tuple[pd.DataFrame, dict]:
    """DEM band profiles (:func:`band_profiles`, interval k0 → k1) and, when
    the model has a band stage, the model's (:func:`model_band_profiles`,
    its last profile) in one DataFrame (column ``source``: "dem" / "model";
    the band_profiles.csv of a run), and a summary dict (strict JSON: NaN
    and infinities are None):

    * ``dem`` (and ``model`` with a band stage): per side the centre values,
      shear sense (sign of the jump of u_t across the band; ω = −Γ/2 in
      simple shear), FWHM of the rotation and strain profiles (d), the
      measured modulus B = m_n/κ (:func:`cosserat_modulus`, total and
      rolling part, N·m, and over each side's own centre-strip p d²); the
      model's (2.14) modulus at its band centre (:func:`model_cosserat_modulus`);
      ``dem`` also the axial strains −ε22 at k0 and k1 (run history).
    * ``couple_stress`` (:func:`_couple_stress`): the DEM band's rolling
      modulus and the model's (2.14) rolling modulus at the DEM's own state
      (N = Z and N = N(ν)), both in N·m and over ONE p d², both rolling laws
      (:func:`dem_rolling_law`, :func:`model_rolling_law`) and
      ``like_for_like`` (:func:`same_rolling_law`).

    ``rolling`` as in :func:`band_profiles`.  The summary's ``dem.rolling``
    says which moments were used and ``dem.balance_rms`` the RMS per-disk imbalance Σ_c M^c + Σ_c l×f over
    the RMS Σ_c l×f of the profiled disks (0 for moments that balance).
    """
    moments, how = _rolling_moments(dem_run, k1, rolling)
    s1 = dem_run.snapshot(k1)
    dem_df = band_profiles(dem_run, band, k0, k1, strip=strip, rolling=moments)
    dem_df.attrs["rolling"] = how
    sums = contact_sums(s1, moments)
    inner = region_mask(s1)
    tq = sums.torque[inner]
    balance = float(np.sqrt(np.mean((sums.rolling[inner] + tq) ** 2)) / np.sqrt(np.mean(tq ** 2)))
    e22 = dem_run.history["eps22"]
    summary = {"dem": {**_side_summary(dem_df, dem_df.attrs["beta_deg"]), "rolling": how,
                       "balance_rms": balance, "k0": int(k0), "k1": int(k1),
                       "axial_strain_k0": -float(e22.iloc[k0]), "axial_strain_k1": -float(e22.iloc[k1])}}
    frames = [dem_df.assign(source="dem")]
    band_roll = None
    if len(model.profiles):
        mod_df = model_band_profiles(model)
        summary["model"] = {**_side_summary(mod_df, mod_df.attrs["beta_deg"]),
                            "increment": mod_df.attrs["increment"], "band_shear": mod_df.attrs["shear"]}
        m = model_cosserat_modulus(model)
        p = summary["model"]["pressure_centre"]
        d = float(mod_df.attrs["d"])
        summary["model"].update({"modulus_2_14": m["modulus"], "modulus_2_14_roll": m["modulus_roll"],
                                 "modulus_2_14_over_p_d2": m["modulus"] / (p * d * d),
                                 "modulus_2_14_roll_over_p_d2": m["modulus_roll"] / (p * d * d)})
        frames.append(mod_df.assign(source="model"))
        band_roll = m["modulus_roll"]
    summary["couple_stress"] = _couple_stress(dem_run, model.params, dem_df,
                                              k1, band_roll)
    df = pd.concat(frames, ignore_index=True)
    strict = dem.jsonable(summary)  # NaN → None, as in the saved cosserat.json
    return df[["source"] + [c for c in df.columns if c != "source"]], strict


_PANELS = (("u_t", ("u_t",), "m"), ("shear strain γ", ("gamma",), "—"),
           ("rotation", ("theta_p", "omega", "theta_rel"), "rad"),
           ("curvature κ", ("kappa",), "rad/m"), ("ν (nominal)", ("nu",), "—"),
           ("normal stress", ("sigma11", "sigma22"), "N/m"),
           ("shear stress", ("sigma12", "sigma21", "sigma_anti"), "N/m"),
           ("couple stress", ("m1", "m2", "m1_roll", "m2_roll"), "N"))


def _num(x, fmt: str = ".3g") -> str:
    """A number of a summary for a sentence: None (a NaN in strict JSON) → n/a."""
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def _law_text(law: dict) -> str:
    """A rolling law of :func:`dem_rolling_law` in words."""
    if law["law"] == "none":
        return "none"
    k = (f"k = {law['k_ms']:.4g} N·m" if law["k_ms"] == law["k_gs"] else
         f"k_MS = {law['k_ms']:.4g}, k_GS = {law['k_gs']:.4g} N·m")
    cap = "uncapped" if law["eta"] is None else f"capped at η R_eff|f_n|, η = {law['eta']:.3g}"
    return f"{law['law']} ({k}, {cap})"


def couple_stress_line(c: dict) -> str:
    """The couple-stress clause of :func:`summary_line` from a summary's
    ``couple_stress``: both rolling moduli over one p d², and the label
    when the two rolling laws differ (then not a verdict on (2.14))."""
    dm, mm = c["dem"], c["model"]
    text = (f"couple stress over one p d² (p = {_num(c['p'])} N/m, the DEM interior's at snapshot "
            f"{c['k1']}; d = {_num(c['d'])} m): the DEM band's B_roll = {_num(dm['modulus_roll'])} ± "
            f"{_num(dm['modulus_roll_se'], '.2g')} N·m = {_num(dm['modulus_roll_over_p_d2'])} ± "
            f"{_num(dm['modulus_roll_over_p_d2_se'], '.2g')} p d², the model's (2.14) rolling modulus "
            f"at the DEM's state (its strain, ν = {_num(c['nu'])}) {_num(mm['modulus_roll_at_z'])} N·m "
            f"= {_num(mm['modulus_roll_at_z_over_p_d2'])} p d² with N = Z = {_num(c['Z'])}, "
            f"{_num(mm['modulus_roll_at_active_z_over_p_d2'])} p d² with its active contacts equal "
            f"to Z ({_num(mm['modulus_roll_at_n_over_p_d2'])} p d² with N(ν) = {_num(c['N_nu'])}); "
            f"the DEM's own network under an affine rotation field "
            f"{_num(dm['modulus_roll_affine_over_p_d2'])} p d², so the band's rotational affinity "
            f"is {_num(dm['rotational_affinity'])} ± {_num(dm['rotational_affinity_se'], '.2g')}")
    if "modulus_roll_band" in mm:
        text += f", at its own band centre {_num(mm['modulus_roll_band_over_p_d2'])} p d²"
    return text + "; " + like_for_like_label(c)


def like_for_like_label(c: dict) -> str:
    """What a summary's ``couple_stress`` compares: "like for like" with the
    one rolling law, or "NOT like for like" with both laws and "not a
    verdict on (2.14)"."""
    dem_law, model_law = c["dem"]["rolling_law"], c["model"]["rolling_law"]
    if c["like_for_like"]:
        return f"like for like (both rolling {_law_text(dem_law)})"
    return (f"NOT like for like (DEM rolling {_law_text(dem_law)}, model {_law_text(model_law)}): "
            "two materials, not a verdict on (2.14)")


def summary_line(summary: dict) -> str:
    """One sentence for a report (from :func:`cosserat_comparison`): per side
    (the model only with a band stage) the rotation at the band centre
    relative to the shear sense and the width of the rotation profile, then
    :func:`couple_stress_line`."""
    parts = []
    for side in ("dem", "model"):
        if side not in summary:
            parts.append("model: no band stage")
            continue
        s = summary[side]
        sense = s["shear_sense"]
        th, om = ((None, None) if sense is None or s["theta_p_centre"] is None
                  or s["omega_centre"] is None else
                  (s["theta_p_centre"] * sense, s["omega_centre"] * sense))
        parts.append(f"{'DEM' if side == 'dem' else 'model'}: θ_p(0)·sense = {_num(th, '+.3g')} rad, "
                     f"ω(0)·sense = {_num(om, '+.3g')} rad, FWHM of θ_p "
                     f"{_num(s['theta_p_fwhm_d'], '.1f')} d")
    return "; ".join(parts) + "; " + couple_stress_line(summary["couple_stress"]) + "."


#: legend labels of the profile panels: symbols and words, never the column names
_LABELS = {"theta_p": "θ_p (particle rotation)", "omega": "ω (continuum rotation)",
           "theta_rel": "θ_p − ω", "sigma11": "σ11", "sigma22": "σ22", "sigma12": "σ12",
           "sigma21": "σ21", "sigma_anti": "½(σ12 − σ21)"}
#: legend labels of the couple-stress panel: which couple stress each side shows
_COUPLE_LABELS = {"dem": {"m1": "m1 = Σ l1(M + l×f)/A", "m2": "m2 (whole moment about the centre)",
                          "m1_roll": "m1_roll = Σ l1 M/A", "m2_roll": "m2_roll (rolling part)"},
                  "model": {"m1": "μ1 of (2.14)", "m2": "μ2 of (2.14) (the paper's sign)",
                            "m1_roll": "μ1 rolling part (k_MS, k_GS)",
                            "m2_roll": "μ2 rolling part"}}


def plot_band_profiles(df: pd.DataFrame, summary: dict | None = None):
    """A matplotlib Figure (Agg canvas, pyplot untouched) of
    :func:`cosserat_comparison`'s DataFrame: one row per quantity, the DEM
    (with ±SE bars) on the left and the model on the right, against ξ in
    mean diameters (the model's column empty without a band stage);
    ``summary`` adds the moduli to the column titles.  The
    couple-stress panels say which couple stress is shown: the DEM's m is
    the whole moment about the disk centre (its force part has the opposite
    sign of the paper's (1.2)), the model's is (2.14)'s μ; the rolling parts
    are like for like."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 2.1 * len(_PANELS)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(_PANELS), 2, sharex="col")
    for col, source in enumerate(("dem", "model")):
        part = df[df["source"] == source]
        for row, (title, names, unit) in enumerate(_PANELS):
            ax = axes[row, col]
            if not len(part):
                ax.set_axis_off()  # no band stage: the title says so
                continue
            for name in names:
                style = "--" if name.endswith("_roll") or name in ("omega", "sigma_anti") else "-"
                label = _COUPLE_LABELS[source].get(name, _LABELS.get(name, name))
                if source == "dem":
                    ax.errorbar(part["xi_d"], part[name], yerr=part[name + "_se"], fmt="o" + style,
                                ms=2.5, lw=1, capsize=0, label=label)
                else:
                    ax.plot(part["xi_d"], part[name], style, lw=1.2, label=label)
            ax.axvline(0.0, color="0.8", lw=0.6)
            ax.set_ylabel(f"{title} ({unit})", fontsize=8)
            ax.tick_params(labelsize=7)
            if len(names) > 1:
                ax.legend(fontsize=6, loc="best")
        axes[-1, col].set_xlabel("ξ (mean diameters from the band centre)", fontsize=8)
        head = "DEM" if source == "dem" else "model"
        s = (summary or {}).get(source)
        if s is not None:
            head += (f" (β = {_num(s['beta_deg'], '.0f')}°, shear sense {_num(s['shear_sense'], '+.0f')})"
                     f"  B = m_n/κ = {_num(s['modulus'])} N·m (roll {_num(s['modulus_roll'])})")
            if source == "model":
                head += f"\n(2.14): {_num(s['modulus_2_14'])} N·m (roll {_num(s['modulus_2_14_roll'])})"
        elif source == "model":
            head += ": no band stage, no profiles"
            if summary is not None:
                c = summary["couple_stress"]["model"]
                head += (f"\n(2.14) rolling modulus at the DEM's state: "
                         f"{_num(c['modulus_roll_at_z'])} N·m (N = Z)")
        axes[0, col].set_title(head, fontsize=8)
    fig.tight_layout()
    return fig
