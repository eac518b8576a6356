"""The model alone (package ``continuum``): the stress at one state and the
biaxial test's bifurcation.

Shows, for the parameters of the shipped scenario ``paper``:

* :func:`continuum.stress` at the unstrained state ε = 0, κ = 0: the
  isotropic stress σ11 = σ22 = a(ν0) f_initial of (2.13) with a(ν) of
  (2.15), −8.6496e5 N/m (2D stress), and no couple stress;
* the same at ε22 = −0.001 (axial compression, ε11 = 0): σ22 more
  compressive than σ11, so q/p = (σ11 − σ22)/(−σ11 − σ22) > 0;
* :func:`continuum.biaxial`: the homogeneous path under constant σ11 until
  the Cosserat localisation condition (3.5) first holds (the first
  bifurcation: its axial strain, void ratio change Δν, which the paper puts at
  −0.05, and band angle θ from x1), then a short band stage at the paper's
  θb = 65° (cut at band-centre shear 0.02 to stay quick).

Run it with the packages installed (``python -m pip install -e .``; from a
checkout without installing, ``PYTHONPATH=.`` in its root), about 10 s on
a 2-core machine:

    python examples/model_alone.py
"""

import numpy as np

import continuum


def main() -> None:
    params, options = continuum.load_model_scenario("paper")
    iso = continuum.stress(params, np.zeros((2, 2)), np.zeros(2))
    print(f"isotropic stress: sigma11 = {iso.sigma[0, 0]:.6e} N/m, "
          f"sigma22 = {iso.sigma[1, 1]:.6e} N/m, sigma12 = {iso.sigma[0, 1]:.3e} N/m, "
          f"couple = {np.abs(iso.couple).max():.3e} N")
    s = continuum.stress(params, np.diag([0.0, -0.001]), np.zeros(2)).sigma
    q_p = (s[0, 0] - s[1, 1]) / (-s[0, 0] - s[1, 1])
    print(f"at eps22 = -0.001: sigma11 = {s[0, 0]:.6e} N/m, sigma22 = {s[1, 1]:.6e} N/m, "
          f"q/p = {q_p:.6f}")
    options = dict(options, max_band_shear=0.02)
    r = continuum.biaxial_from_scenario(params, options)
    b = r.bifurcation
    print(f"bifurcation found: {b['found']}")
    print(f"bifurcation: eps22 = {b['eps22']:.6f}, delta_nu = {b['delta_nu']:.6f}, "
          f"theta_deg = {b['theta_deg']:.3f} (conjugate {b['conjugate_theta_deg']:.3f}), "
          f"sigma22/sigma11 = {b['sigma22_over_sigma11']:.4f}")
    print(f"band at {b['band_angle_deg']:.1f} deg: onset eps22 = {b['onset_eps22']:.6f}, "
          f"thickness at shear {b['band_shear_final']:.2f} = {b['thickness_final_d']:.3f} d")


if __name__ == "__main__":
    main()
