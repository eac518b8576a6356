"""Configuration of a DEM biaxial test (SI units at the API)."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from dataclasses import dataclass
from typing import Any

from ._io import strict_json

__all__ = ["BiaxialConfig", "RENAMED_FIELDS", "RenamedWarning", "renamed_fields"]

#: the older names of BiaxialConfig fields (the config.json of runs written
#: before, the [dem] table of older scenario files): old name -> field,
#: the model's names (continuum.ModelParams)
RENAMED_FIELDS = {"radius_mean": "radius", "friction": "mu", "rolling_k_ms": "k_ms",
                  "rolling_k_gs": "k_gs"}


class RenamedWarning(FutureWarning):
    """An old field name read as its new one (:data:`RENAMED_FIELDS`)."""


def renamed_fields(d: dict[str, Any], where: str = "BiaxialConfig",
                   renamed: dict[str, str] = RENAMED_FIELDS) -> dict[str, Any]:
    """``d`` with the old names of ``renamed`` {old: new} (default
    :data:`RENAMED_FIELDS`) replaced by the new ones, with one one-line
    :class:`RenamedWarning` naming them
    (``"<where>: old name(s) read as the new: <old> -> <new>, ..."``); an
    old name given beside its new one raises ValueError naming both.

    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     renamed_fields({"friction": 0.3, "seed": 1, "radius_mean": 0.005}, "config.json")
    {'mu': 0.3, 'seed': 1, 'radius': 0.005}
    >>> str(w[0].message)
    'config.json: old name(s) read as the new: friction -> mu, radius_mean -> radius'
    """
    old = [k for k in d if k in renamed]
    for key in old:
        new = renamed[key]
        if new in d:
            raise ValueError(f"{where}: {key} = {d[key]!r} and {new} = {d[new]!r} are the same "
                             f"key ({key} is its old name); give {new} only")
    if old:
        moves = ", ".join(f"{k} -> {renamed[k]}" for k in old)
        warnings.warn(f"{where}: old name(s) read as the new: {moves}", RenamedWarning,
                      stacklevel=3)
    return {renamed.get(k, k): v for k, v in d.items()}

ROLLING_LAWS = ("none", "elastic_plastic", "ms_gs", "ms_gs_capped")
LATERAL_BOUNDARIES = ("flexible", "walls")
CONTACT_LAWS = ("rigid", "spring")
DT_FRACTION_MAX = 0.1  # 0.2 was measured to change q/p by 18 % (docs/dem.md)


def _check_range(name: str, value: float, lo: float, hi: float,
                 lo_open: bool = False, hi_open: bool = False) -> None:
    """Raise ``ValueError`` unless ``lo (<|<=) value (<|<=) hi``."""
    ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not ok_type or not math.isfinite(value):
        raise ValueError(f"{name} = {value!r}; expected a finite number in "
                         f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}")
    below = value <= lo if lo_open else value < lo
    above = value >= hi if hi_open else value > hi
    if below or above:
        raise ValueError(f"{name} = {value!r}; expected a value in "
                         f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}")


@dataclass(frozen=True)
class BiaxialConfig:
    """A validated DEM biaxial test: packing, contact law, loading, output.

    All fields are SI (2D: forces per unit thickness in N, i.e. a slab of
    unit thickness; 2D stress in N/m; 2D density in kg/m^2).  Invalid values
    raise ``ValueError`` naming the field, the value and the allowed range.

    Attributes
    ----------
    n_particles : int
        Number of disks, 20 ... 200 000.
    radius : float, m
        Mean disk radius (the paper's R).
    radius_ratio : float
        r_max / r_min of the uniform radius distribution, 1 ... 5.
    density : float, kg/m^2
        2D density (mass per unit area of a disk).
    mu : float
        Interparticle Coulomb friction coefficient mu during the biaxial stage.
    contact_law : {"rigid", "spring"}
        Contact law.  ``rigid`` (default): pymunk's impulse solver, no contact stiffness.
        ``spring``: the model's contact law (paper (2.2)-(2.5)): linear
        normal spring ``kn`` plus a dashpot, no tension; incremental
        tangential spring ``kt`` capped at ``mu * |f_n|`` (platens:
        ``platen_friction``); see :mod:`dem._spring`.
    kn : float, N/m
        Normal contact stiffness of the spring law (the paper's 4e7 N/m);
        unused by the rigid law.
    kt : float, N/m
        Tangential contact stiffness of the spring law (the paper's 4e7 N/m);
        unused by the rigid law.
    normal_damping : float
        Damping ratio zeta of the spring law's normal dashpot,
        ``c_n = 2 zeta sqrt(m_eff kn)`` (restitution
        ``exp(-pi zeta / sqrt(1 - zeta**2))``), 0 ... 1 (exclusive).
    dt_fraction : float
        Time step of the spring law as a fraction of ``sqrt(m_min / kn)``
        (m_min the mass of the smallest disk), 0 ... 0.1; the rigid law uses
        ``dt_scaled``.  q/p at 0.1 is within about 1 % of that at 0.05;
        0.2 was 18 % off (the rotational modes of the tangential springs
        are the fastest ones).
    rolling : {"none", "elastic_plastic", "ms_gs", "ms_gs_capped"}
        Rolling resistance law.  ``elastic_plastic``: a rotational spring on
        the relative rotation of each contact pair, capped at
        ``rolling_eta * R_eff * |f_n|``.  ``ms_gs`` (spring law only): the
        model's (2.11)-(2.12), a rotational spring on the relative rotation
        of the pair of stiffness ``k_ms`` while the contact sticks
        and ``k_gs`` while it slides; ``ms_gs_capped`` adds the cap
        ``rolling_eta * R_eff * |f_n|``.
    rolling_stiffness : float or None, N m / rad
        Rolling spring stiffness; ``None`` means ``10 * confining_pressure *
        (2 * radius)**2`` (yield at a relative rotation of about
        ``rolling_eta / 40`` rad).
    rolling_eta : float
        Dimensionless rolling-resistance coefficient eta.
    k_ms : float, N m / rad
        Rolling stiffness of ``ms_gs`` in microslip; the same number as the
        model's k_MS (N m) of M = 2 k R kappa.n (docs/dem.md derives the
        mapping).  Default: the model's default R**2 kt / 4 for R = 5 mm,
        kt = 4e7 N/m.
    k_gs : float, N m / rad
        Rolling stiffness of ``ms_gs`` in gross slip; the same number as the
        model's k_GS (N m), mapped as ``k_ms``.
    rolling_damping : float
        Viscous rolling damping as a fraction of the critical damping of the
        rolling spring of a contact pair (the damped moment is capped too).
    confining_pressure : float, N/m
        Magnitude of the confining stress (sigma11 = -confining_pressure).
    aspect_ratio : float
        Specimen height / width.
    lateral_boundary : {"flexible", "walls"}
        Lateral boundary.  ``flexible``: a pressure membrane on the boundary disks (default);
        ``walls``: force-controlled rigid walls.
    platen_friction : float
        Platen-disk friction coefficient.  pymunk multiplies the two shapes'
        coefficients, so a non-zero value needs ``mu > 0``.
    inertial_number : float
        Target inertial number I = |eps22_dot| d_mean sqrt(density / p),
        which sets the platen velocity.
    axial_strain_max : float
        Final axial strain magnitude (engineering, |eps22|), 0 ... 0.5.
    output_every : float
        Output interval in axial strain magnitude.
    seed : int
        Seed of the random placement.
    compaction_friction : float
        Interparticle friction during isotropic compaction (low: dense).
    dt_scaled : float
        Time step in units of d_mean * sqrt(density / confining_pressure).
    solver_iterations : int
        pymunk solver iterations per step.
    hold_steps : int
        Steps before loading with the platens servo-controlled to the
        confining pressure; the first history row (the isotropic state)
        averages over the second half of them.
    membrane_update_every : int or None
        Steps between two detections of the flexible boundary; ``None``:
        200 for the rigid law, 20 for the spring law.  Each detection
        changes the membrane loads at once; soft contacts turn that jump
        into elastic ringing, so they need smaller, more frequent ones.
    stress_sample_every : int
        Steps between two samples of the stress sums averaged over an output
        interval (Love-Weber, boundary average, platens); 1 samples every
        step.  Every step is sampled while the platens are servo-controlled.
    checkpoint_every_s : float, s
        Wall-clock interval between checkpoints (taken at output steps);
        0 (the default) checkpoints at every output step, so an interrupted
        run loses at most one output interval.

    Examples
    --------
    >>> cfg = BiaxialConfig(n_particles=200)
    >>> cfg.radius
    0.005
    >>> BiaxialConfig(mu=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: mu = -1.0; expected a value in [0.0, 10.0]
    """

    n_particles: int = 4000
    radius: float = 0.005
    radius_ratio: float = 1.5
    density: float = 2650.0
    mu: float = 0.5
    contact_law: str = "rigid"
    kn: float = 4.0e7
    kt: float = 4.0e7
    normal_damping: float = 0.5
    dt_fraction: float = 0.1
    rolling: str = "elastic_plastic"
    rolling_stiffness: float | None = None
    rolling_eta: float = 0.1
    k_ms: float = 250.0
    k_gs: float = 250.0
    rolling_damping: float = 0.2
    confining_pressure: float = 1.0e5
    aspect_ratio: float = 2.0
    lateral_boundary: str = "flexible"
    platen_friction: float = 0.1
    inertial_number: float = 1.0e-4
    axial_strain_max: float = 0.15
    output_every: float = 0.0025
    seed: int = 0
    compaction_friction: float = 0.0
    dt_scaled: float = 0.02
    solver_iterations: int = 10
    hold_steps: int = 1000
    membrane_update_every: int | None = None
    stress_sample_every: int = 5
    checkpoint_every_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("n_particles", "seed", "solver_iterations", "hold_steps",
                     "membrane_update_every", "stress_sample_every"):
            v = getattr(self, name)
            if v is None and name == "membrane_update_every":
                continue
            if not isinstance(v, int) or isinstance(v, bool):
                raise ValueError(f"{name} = {v!r}; expected an integer")
        _check_range("n_particles", self.n_particles, 20, 200_000)
        _check_range("seed", self.seed, 0, 2**32 - 1)
        _check_range("solver_iterations", self.solver_iterations, 1, 1000)
        _check_range("hold_steps", self.hold_steps, 1, 10**7)
        if self.membrane_update_every is not None:
            _check_range("membrane_update_every", self.membrane_update_every, 1, 10**4)
        _check_range("stress_sample_every", self.stress_sample_every, 1, 1000)
        _check_range("radius", self.radius, 0.0, 1.0e3, lo_open=True)
        _check_range("radius_ratio", self.radius_ratio, 1.0, 5.0)
        _check_range("density", self.density, 0.0, 1.0e9, lo_open=True)
        _check_range("mu", self.mu, 0.0, 10.0)
        if self.contact_law not in CONTACT_LAWS:
            raise ValueError(f"contact_law = {self.contact_law!r}; expected one of {CONTACT_LAWS}")
        _check_range("kn", self.kn, 0.0, 1.0e15, lo_open=True)
        _check_range("kt", self.kt, 0.0, 1.0e15, lo_open=True)
        _check_range("normal_damping", self.normal_damping, 0.0, 1.0, hi_open=True)
        _check_range("dt_fraction", self.dt_fraction, 0.0, DT_FRACTION_MAX, lo_open=True)
        if self.rolling not in ROLLING_LAWS:
            raise ValueError(f"rolling = {self.rolling!r}; expected one of {ROLLING_LAWS}")
        if self.rolling.startswith("ms_gs") and self.contact_law != "spring":
            raise ValueError(f"rolling = {self.rolling!r} with contact_law = "
                             f"{self.contact_law!r}; the model's rolling law needs contact_law = 'spring'")
        _check_range("k_ms", self.k_ms, 0.0, 1.0e15)
        _check_range("k_gs", self.k_gs, 0.0, 1.0e15)
        if self.rolling_stiffness is not None:
            _check_range("rolling_stiffness", self.rolling_stiffness, 0.0, 1.0e15,
                         lo_open=True)
        _check_range("rolling_eta", self.rolling_eta, 0.0, 10.0)
        _check_range("rolling_damping", self.rolling_damping, 0.0, 1.0)
        _check_range("confining_pressure", self.confining_pressure, 0.0, 1.0e12,
                     lo_open=True)
        _check_range("aspect_ratio", self.aspect_ratio, 0.25, 8.0)
        if self.lateral_boundary not in LATERAL_BOUNDARIES:
            raise ValueError(f"lateral_boundary = {self.lateral_boundary!r}; "
                             f"expected one of {LATERAL_BOUNDARIES}")
        _check_range("platen_friction", self.platen_friction, 0.0, 10.0)
        if self.platen_friction > 0 and self.mu == 0 and self.contact_law == "rigid":
            raise ValueError(f"platen_friction = {self.platen_friction!r} with mu = 0.0; "
                             "pymunk multiplies the shapes' coefficients, so platen_friction "
                             "must be 0 when mu is 0")
        _check_range("inertial_number", self.inertial_number, 0.0, 1.0e-2, lo_open=True)
        _check_range("axial_strain_max", self.axial_strain_max, 0.0, 0.5, lo_open=True)
        _check_range("output_every", self.output_every, 0.0, self.axial_strain_max,
                     lo_open=True)
        _check_range("compaction_friction", self.compaction_friction, 0.0, 10.0)
        _check_range("dt_scaled", self.dt_scaled, 0.0, 0.1, lo_open=True)
        _check_range("checkpoint_every_s", self.checkpoint_every_s, 0.0, 1.0e6)

    # -- derived quantities ---------------------------------------------
    @property
    def rolling_stiffness_resolved(self) -> float:
        """Rolling stiffness in N m / rad (``None`` resolved)."""
        if self.rolling_stiffness is not None:
            return float(self.rolling_stiffness)
        return 10.0 * self.confining_pressure * (2.0 * self.radius) ** 2

    @property
    def membrane_update_steps(self) -> int:
        """``membrane_update_every`` resolved (None: 200 rigid, 20 spring)."""
        if self.membrane_update_every is not None:
            return self.membrane_update_every
        return 20 if self.spring else 200

    @property
    def spring(self) -> bool:
        """True under the spring contact law."""
        return self.contact_law == "spring"

    @property
    def time_step_scaled(self) -> float:
        """The time step in internal units (:class:`dem.Units`): ``dt_scaled``
        for the rigid law; ``dt_fraction * sqrt(m_min / kn)`` for the spring
        law, with m_min = pi r_min**2 (internal density 1, r_min = 1 / (1 +
        radius_ratio)) and kn / confining_pressure the internal stiffness."""
        if not self.spring:
            return self.dt_scaled
        r_min = 1.0 / (1.0 + self.radius_ratio)
        return self.dt_fraction * math.sqrt(math.pi * r_min ** 2 * self.confining_pressure / self.kn)

    @property
    def kn_over_p(self) -> float:
        """The stiffness number kn / confining_pressure (dimensionless, 2D);
        the model's kn = 4e7 N/m at its isotropic stress 8.65e5 N/m gives
        about 46."""
        return self.kn / self.confining_pressure

    def replace(self, **changes: Any) -> "BiaxialConfig":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields (JSON-ready)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "BiaxialConfig") -> "BiaxialConfig":
        """Build from a dict; an old field name is read as its new one with a
        :class:`RenamedWarning` naming ``where`` (:func:`renamed_fields`);
        unknown keys raise ``ValueError``."""
        d = renamed_fields(d, where)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown BiaxialConfig fields {unknown}; expected a subset of {sorted(names)}")
        return cls(**d)

    def to_json(self) -> str:
        """Strict JSON text of :meth:`to_dict`."""
        return strict_json(self.to_dict(), indent=2, sort_keys=True)

    @classmethod
    def from_json(cls, text: str, where: str = "BiaxialConfig") -> "BiaxialConfig":
        """Inverse of :meth:`to_json` (an older file's field names read as
        :meth:`from_dict` does, its warnings naming ``where``)."""
        return cls.from_dict(json.loads(text), where)

    def packing_key(self) -> dict[str, Any]:
        """The fields a packing depends on (packings are shared between
        configurations that agree on these)."""
        keys = ("n_particles", "radius", "radius_ratio", "density",
                "confining_pressure", "aspect_ratio", "seed", "compaction_friction",
                "dt_scaled", "solver_iterations")
        key = {k: getattr(self, k) for k in keys}
        if self.spring:  # compacted under the spring law (rigid keys unchanged)
            key.update({k: getattr(self, k) for k in ("contact_law", "kn", "kt", "normal_damping",
                                                      "dt_fraction")})
        return key


