"""`python -m continuum`: the paper's isotropic state and σ along a strain path.

Prints the isotropic stress (χ = χ* = 0, ε = 0) and a table of σ, the active
coordination number and the contact-mode widths along uniaxial compression
ε22 = 0 … −2 % (ε11 = 0), with the paper's section-4 parameters.
"""

import numpy as np
import pandas as pd

import continuum


def main():
    p = continuum.paper_params()
    s0 = continuum.stress(p, np.zeros((2, 2)), np.zeros(2))
    print("paper parameters:", p)
    print(f"isotropic state: sigma11 = sigma22 = {s0.sigma[0, 0]:.6e} N/m, "
          f"N = {float(s0.n_active):.4f}")
    e22 = np.linspace(0.0, -0.02, 11)
    eps = np.zeros((e22.size, 2, 2))
    eps[:, 1, 1] = e22
    s = continuum.stress(p, eps, np.zeros(2))
    widths = np.degrees(s.regions.mode_widths())
    table = pd.DataFrame({"eps22": e22, "sigma11 [N/m]": s.sigma[:, 0, 0],
                          "sigma22 [N/m]": s.sigma[:, 1, 1], "N_active": s.n_active,
                          **{f"{name} [deg]": widths[:, k]
                             for k, name in enumerate(continuum.MODE_NAMES)}})
    with pd.option_context("display.width", 140, "display.float_format", "{:.5g}".format):
        print(table.to_string(index=False))


if __name__ == "__main__":
    main()
