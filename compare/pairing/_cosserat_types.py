"""The records of the Cosserat comparison (:func:`compare.cosserat_comparison`):
each side's profiles summarised, the couple stress like for like, and the
whole of ``Comparison.cosserat`` (``cosserat.json``).

Every record is a frozen dataclass with ``to_dict`` (its fields in order,
NaN kept: :func:`dem.strict_json` writes it null) and ``from_dict`` (the
inverse on that strict JSON: a null float is NaN again), so that a
comparison written before the records existed reads back to the same
objects and writes the same ``cosserat.json``.  Units: moduli B in N·m,
B/(p d²) dimensionless, p in N/m, d in m, widths in mean diameters d,
rotations in rad, curvature in rad/m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..measures._cosserat_model import RollingLaw
from ..measures._records import Record, nan_floats

__all__ = ["DemCosseratSide", "ModelCosseratSide", "DemRollingModulus", "ModelRollingModulus",
           "CoupleStressComparison", "CosseratSummary", "CosseratComparison"]


@dataclass(frozen=True, eq=False, kw_only=True)
class _CosseratSide(Record):
    """One side's profiles across the band, summarised (the fields of both sides).

    beta_deg : float
        The band direction (deg from x1).
    shear_sense : float
        Sign of the jump of u_t across the band (±1; NaN with fewer than two
        finite values; ω = −Γ/2 in simple shear).
    theta_p_centre, omega_centre, theta_rel_centre : float
        θ_p, ω and θ_p − ω in the centre strip (rad), θ_p and ω with their ``_se``.
    kappa_max_abs, sigma_anti_max_abs : float
        max |κ| (rad/m) and max |½(σ12 − σ21)| (N/m) over the strips.
    pressure_centre : float
        p = −½(σ11 + σ22) of the centre strip (N/m).
    theta_p_fwhm_d, gamma_fwhm_d : float
        FWHM of the θ_p and γ profiles (mean diameters; NaN if a half level
        is not crossed).
    modulus, modulus_roll : float
        B = m_n/κ over the strips, total and rolling part (N·m,
        :func:`compare.cosserat_modulus`), each with its ``_se``.
    p_d2 : float
        The centre strip's p times d² (N·m); ``modulus_over_p_d2`` and
        ``modulus_roll_over_p_d2`` the moduli over it (NaN unless p > 0).
    """

    beta_deg: float
    shear_sense: float
    theta_p_centre: float
    omega_centre: float
    theta_p_centre_se: float
    omega_centre_se: float
    theta_rel_centre: float
    kappa_max_abs: float
    sigma_anti_max_abs: float
    pressure_centre: float
    theta_p_fwhm_d: float
    gamma_fwhm_d: float
    modulus: float
    modulus_se: float
    modulus_roll: float
    modulus_roll_se: float
    p_d2: float
    modulus_over_p_d2: float
    modulus_roll_over_p_d2: float


@dataclass(frozen=True, eq=False, kw_only=True)
class DemCosseratSide(_CosseratSide):
    """The DEM band's profiles summarised (the fields of the model's side, then):

    rolling : str
        Which rolling moments were used (:func:`compare.rolling_moments`).
    balance_rms : float
        RMS per-disk imbalance Σ_c M^c + Σ_c l×f over the RMS Σ_c l×f of the
        interior disks at k1 (0 for moments that balance).
    k0, k1 : int
        The DEM snapshots profiled; ``axial_strain_k0``, ``axial_strain_k1``
        their −ε22 (run history).
    """

    rolling: str
    balance_rms: float
    k0: int
    k1: int
    axial_strain_k0: float
    axial_strain_k1: float


@dataclass(frozen=True, eq=False, kw_only=True)
class ModelCosseratSide(_CosseratSide):
    """The model's band profile summarised (the fields of the DEM's side, then):

    increment : int
        The model's band-stage increment of the profile; ``band_shear`` its
        band-centre shear.
    modulus_2_14, modulus_2_14_roll : float
        The model's (2.14) modulus a(ν) s·T·s at its band centre and its
        rolling part (N·m, :func:`compare.model_cosserat_modulus`), and both
        over the centre strip's p d² (``_over_p_d2``).
    """

    increment: int
    band_shear: float
    modulus_2_14: float
    modulus_2_14_roll: float
    modulus_2_14_over_p_d2: float
    modulus_2_14_roll_over_p_d2: float


@dataclass(frozen=True, eq=False, kw_only=True)
class DemRollingModulus(Record):
    """The DEM band's side of the couple stress like for like.

    modulus_roll : float
        B_roll = m_n/κ of the band's rolling moments (N·m), with its ``_se``,
        and both over the comparison's one p d² (``_over_p_d2``).
    rolling_law : RollingLaw
        The DEM's rolling law (:func:`compare.dem_rolling_law`).
    modulus_roll_affine : float
        :func:`compare.affine_rolling_modulus` of the DEM's own network at k1
        (N·m) and over p d².
    rotational_affinity : float
        modulus_roll / modulus_roll_affine, with its ``_se`` (NaN when the
        affine modulus is 0).
    """

    modulus_roll: float
    modulus_roll_se: float
    modulus_roll_over_p_d2: float
    modulus_roll_over_p_d2_se: float
    rolling_law: RollingLaw
    modulus_roll_affine: float
    modulus_roll_affine_over_p_d2: float
    rotational_affinity: float
    rotational_affinity_se: float

    @classmethod
    def _readers(cls):
        return {"rolling_law": RollingLaw.from_dict}


@dataclass(frozen=True, eq=False, kw_only=True)
class ModelRollingModulus(Record):
    """The model's side of the couple stress like for like: its (2.14)
    rolling modulus at the DEM's state (N·m, :func:`compare.model_rolling_modulus`),
    each also over the comparison's one p d² (``_over_p_d2``).

    modulus_roll_at_z, modulus_roll_at_n, modulus_roll_at_active_z : float
        With N = Z (the DEM's active contacts), N = N(ν), and N such that the
        model's active contacts equal Z (N = Z / contact_fraction).
    contact_fraction : float
        The Φ-weighted fraction of directions the model keeps in contact at
        the DEM's strain.
    rolling_law : RollingLaw
        The model's rolling law (:func:`compare.model_rolling_law`).
    modulus_roll_band : float or None
        The model's (2.14) rolling modulus at its own band centre (None
        without a band stage: not in the JSON object).
    """

    modulus_roll_at_z: float
    modulus_roll_at_n: float
    modulus_roll_at_z_over_p_d2: float
    modulus_roll_at_n_over_p_d2: float
    modulus_roll_at_active_z: float
    modulus_roll_at_active_z_over_p_d2: float
    contact_fraction: float
    rolling_law: RollingLaw
    modulus_roll_band: float | None = None
    modulus_roll_band_over_p_d2: float | None = None

    _OMIT_NONE: ClassVar[tuple[str, ...]] = ("modulus_roll_band", "modulus_roll_band_over_p_d2")

    @classmethod
    def _readers(cls):
        return {"rolling_law": RollingLaw.from_dict}


@dataclass(frozen=True, eq=False, kw_only=True)
class CoupleStressComparison(Record):
    """The couple stress like for like: the DEM band's rolling modulus beside
    the model's (2.14) one at the DEM's own state, both over ONE p d².

    k1 : int
        The DEM snapshot of the state.
    p, d, p_d2 : float
        The DEM interior's Love–Weber p at k1 (N/m), the DEM's mean diameter
        (m) and p d² (N·m).
    eps : ((float, float), (float, float))
        The interior region's best-fit strain from snapshot 0 (symmetric part).
    nu, Z : float
        The DEM's ν and Z (active contacts) at k1; ``N_nu`` = N(ν) of the
        model's coordination law, ``nu_in_range`` whether ν is in its range.
    band_normal : (float, float)
        The DEM band's normal n = (−sin β, cos β).
    dem, model : DemRollingModulus, ModelRollingModulus
        The two sides.
    like_for_like : bool
        The two rolling laws are one (:func:`compare.same_rolling_law`).
    """

    k1: int
    p: float
    d: float
    p_d2: float
    eps: tuple
    nu: float
    Z: float
    N_nu: float
    nu_in_range: bool
    band_normal: tuple
    dem: DemRollingModulus
    model: ModelRollingModulus
    like_for_like: bool

    @classmethod
    def _readers(cls):
        return {"eps": nan_floats, "band_normal": nan_floats, "dem": DemRollingModulus.from_dict,
                "model": ModelRollingModulus.from_dict}


@dataclass(frozen=True, eq=False, kw_only=True)
class CosseratSummary(Record):
    """:func:`compare.cosserat_comparison`'s summary: the DEM side, the
    model's (None without a band stage: not in the JSON object) and the
    couple stress like for like."""

    dem: DemCosseratSide
    model: ModelCosseratSide | None = None
    couple_stress: CoupleStressComparison

    _OMIT_NONE: ClassVar[tuple[str, ...]] = ("model",)

    @classmethod
    def _readers(cls):
        return {"dem": DemCosseratSide.from_dict, "model": ModelCosseratSide.from_dict,
                "couple_stress": CoupleStressComparison.from_dict}


@dataclass(frozen=True, eq=False, kw_only=True)
class CosseratComparison(Record):
    """``Comparison.cosserat``: the Cosserat fields across the DEM band, or
    why there are none.

    why : str or None
        Why there are no profiles (None when there are).
    k0, k1 : int or None
        The DEM snapshots profiled; ``interval`` the rule that chose them.
    summary : CosseratSummary or None
        :func:`compare.cosserat_comparison`'s summary.
    line : str or None
        :func:`compare.cosserat_summary_line` of the summary.
    """

    why: str | None = None
    k0: int | None = None
    k1: int | None = None
    interval: str | None = None
    summary: CosseratSummary | None = None
    line: str | None = None

    _OMIT_NONE: ClassVar[tuple[str, ...]] = ("why", "k0", "k1", "interval", "summary", "line")

    @property
    def found(self) -> bool:
        """Whether there are profiles (a summary)."""
        return self.summary is not None

    def to_dict(self) -> dict:
        """``cosserat.json``: ``found``, then ``why`` (none found) or ``k0``,
        ``k1``, ``interval``, ``summary``, ``line`` (``from_dict`` reads
        ``found`` back from the summary)."""
        return {"found": self.found, **super().to_dict()}

    @classmethod
    def _readers(cls):
        return {"summary": CosseratSummary.from_dict}

