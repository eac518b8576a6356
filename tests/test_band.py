"""Band mathematics (continuum/_band.py): (3.5), the characteristic polynomial, modes."""

import numpy as np
import pytest

from continuum import _band as B

RNG = np.random.default_rng(20240517)


def _random_blocks(n):
    L = RNG.normal(size=(n, 2, 2, 2, 2)) * 1e7
    K = RNG.normal(size=(n, 2, 2, 2)) * 1e4
    G = RNG.normal(size=(n, 2, 2, 2)) * 1e4
    H = RNG.normal(size=(n, 2, 2)) * 1e3
    return L, K, G, H


FIELDS = ("P", "A32", "A31", "r1", "r2", "A331", "A332", "A333")


def test_generic_equals_printed_35_for_principal_stress():
    """K = 0 and σ12 = σ21 = 0 (the biaxial test's axes): every printed coefficient agrees."""
    n = 50
    L, _, G, H = _random_blocks(n)
    sigma = np.zeros((n, 2, 2))
    sigma[:, 0, 0] = RNG.normal(size=n) * 1e6
    sigma[:, 1, 1] = RNG.normal(size=n) * 1e6
    th = RNG.uniform(0, np.pi, n)
    gen = B.a_coefficients(L, None, G, H, sigma, th)
    prn = B.a_coefficients_printed(L, G, H, sigma[:, 0, 0] - sigma[:, 1, 1], th)
    for f in FIELDS:
        a, b = getattr(gen, f), getattr(prn, f)
        scale = np.max(np.abs(b)) + 1.0
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * scale, err_msg=f)


def test_printed_geometric_terms_hold_only_in_principal_axes():
    """Symmetric σ with σ12 = τ ≠ 0: the printed (3.5), written with σ11 − σ22 only,
    misses τ·[[s1 s2, −s1²], [−s2², s1 s2]] — derived from g(σ); all else agrees."""
    n = 40
    L, _, G, H = _random_blocks(n)
    S = RNG.normal(size=(n, 2, 2)) * 1e6
    S = 0.5 * (S + np.swapaxes(S, 1, 2))
    th = RNG.uniform(0, np.pi, n)
    gen = B.a_coefficients(L, None, G, H, S, th)
    prn = B.a_coefficients_printed(L, G, H, S[:, 0, 0] - S[:, 1, 1], th)
    s1, s2 = -np.sin(th), np.cos(th)
    tau = S[:, 0, 1]
    extra = tau[:, None, None] * np.stack([np.stack([s1 * s2, -s1**2], -1),
                                            np.stack([-s2**2, s1 * s2], -1)], -2)
    # the difference of two O(|P|) numbers: round-off is ~1e-16·|P|
    np.testing.assert_allclose(gen.P - prn.P, extra, rtol=1e-10, atol=1e-13 * np.abs(prn.P).max())
    for f in FIELDS[1:]:
        np.testing.assert_allclose(getattr(gen, f), getattr(prn, f), rtol=1e-12, atol=1e-6, err_msg=f)


def test_geometric_matrix_matches_paper_a11_term():
    th = np.linspace(0.1, 3.0, 7)
    sigma = np.diag([-1.0e6, -5.0e6])
    g = B.geometric_matrix(sigma, B.band_normal(th))
    s2 = np.cos(th)
    np.testing.assert_allclose(g[:, 0, 0], -0.5 * s2**2 * (-1.0e6 + 5.0e6), rtol=1e-14)


def test_characteristic_polynomial_equals_symbol_determinant():
    """det K(λ) = det(P) λ⁴ (a2 λ² + a1 λ + a0) for random (complex) λ, with K, G ≠ 0."""
    n = 30
    L, K, G, H = _random_blocks(n)
    S = RNG.normal(size=(n, 2, 2)) * 1e6          # non-symmetric stress too
    th = RNG.uniform(0, np.pi, n)
    coef = B.a_coefficients(L, K, G, H, S, th)
    ch = B.characteristic(coef)
    lam = RNG.normal(size=n) * 30 + 1j * RNG.normal(size=n) * 30
    det = np.linalg.det(B.symbol_matrix(coef, lam))
    poly = ch.detP * lam**4 * (ch.a2 * lam**2 + ch.a1 * lam + ch.a0)
    np.testing.assert_allclose(det, poly, rtol=1e-9, atol=0)
    # and the two non-trivial roots make the symbol singular
    for j in range(2):
        r = ch.roots[..., j]
        d = np.abs(np.linalg.det(B.symbol_matrix(coef, r)))
        scale = np.abs(ch.detP * r**4 * ch.a2 * r**2)
        np.testing.assert_array_less(d, 1e-8 * scale)


@pytest.mark.parametrize("theta_b", [0.0, 0.4, 1.1, 2.5])
def test_isotropic_cosserat_boundary_layer_decay(theta_b):
    """Isotropic elastic Cosserat solid: λ = ±δ, δ² = 4 G Gc / ((G + Gc) B), any band angle."""
    lam_, G, Gc, Bm = 3.0e7, 1.2e7, 4.0e6, 2.0e3
    L, K, Gb, H = B.isotropic_cosserat_tangent(lam_, G, Gc, Bm)
    ch = B.characteristic(B.a_coefficients(L, K, Gb, H, np.zeros((2, 2)), theta_b))
    delta = np.sqrt(4 * G * Gc / ((G + Gc) * Bm))
    assert ch.disc > 0
    np.testing.assert_allclose(np.sort(ch.roots.real), [-delta, delta], rtol=1e-12)
    np.testing.assert_allclose(ch.roots.imag, 0.0, atol=1e-12 * delta)
    np.testing.assert_allclose(ch.a1, 0.0, atol=1e-6)


def test_toy_softening_gives_band_of_thickness_pi_over_k():
    """Softening shear modulus G < 0 < G + Gc: λ = ±ik, k² = −4GGc/((G+Gc)B).
    The mode ω̇ = cos ky, V' = −b ω̇ solves (3.1) (integrated, zero traction rate)
    and (3.2), vanishes at y = ±d_b with D = 2 d_b = π/k (OPEN 1, reading 'half')."""
    lam_, G, Gc, Bm = 3.0e7, -2.0e6, 6.0e6, 1.5e3
    L, K, Gb, H = B.isotropic_cosserat_tangent(lam_, G, Gc, Bm)
    th = 0.7
    coef = B.a_coefficients(L, K, Gb, H, np.zeros((2, 2)), th)
    ch = B.characteristic(coef)
    k_exact = np.sqrt(-4 * G * Gc / ((G + Gc) * Bm))
    assert ch.disc < 0
    np.testing.assert_allclose(ch.k, k_exact, rtol=1e-12)
    D = B.band_thickness(ch.k, "half")
    np.testing.assert_allclose(D, np.pi / k_exact, rtol=1e-12)
    np.testing.assert_allclose(B.band_thickness(ch.k, "full"), 2 * np.pi / k_exact, rtol=1e-12)
    # the mode on a fine grid satisfies the equations inside the band
    d_b = D / 2
    y = np.linspace(-d_b, d_b, 4001)
    w, dw, dV = B.eigenmode(ch, y, d_b, "half")
    np.testing.assert_allclose(w[[0, -1]], 0.0, atol=1e-12)
    traction = np.einsum("ij,nj->ni", coef.P, dV) + coef.A32 * w[:, None] + coef.A31 * dw[:, None]
    np.testing.assert_allclose(traction, 0.0, atol=1e-9 * np.abs(coef.P).max())
    d2w = -k_exact**2 * w
    moment = dV @ coef.r2 + coef.A331 * d2w + coef.A332 * dw + coef.A333 * w
    np.testing.assert_allclose(moment, 0.0, atol=1e-8 * abs(coef.A333))


def test_band_thickness_rejects_unknown_reading():
    with pytest.raises(ValueError, match="reading"):
        B.band_thickness(1.0, "quarter")


def test_vectorised_over_states_and_angles():
    n_s, n_a = 4, 9
    L, K, G, H = _random_blocks(n_s)
    S = RNG.normal(size=(n_s, 2, 2)) * 1e6
    th = np.linspace(0.1, 3.0, n_a)
    ch = B.characteristic(B.a_coefficients(L[:, None], K[:, None], G[:, None], H[:, None],
                                           S[:, None], th[None, :]))
    assert ch.disc.shape == (n_s, n_a)
    one = B.characteristic(B.a_coefficients(L[2], K[2], G[2], H[2], S[2], th[5]))
    np.testing.assert_allclose(ch.disc[2, 5], one.disc, rtol=1e-12)


def test_geometric_matrix_from_the_nominal_stress_rate():
    """g V'' = s_β d/dy of the initial-stress part of the nominal stress rate,
    Ṗ = σ̊ + Wσ − σW + σ tr(l) − σ lᵀ with l = V'⊗s and W = ½(l − lᵀ), for a
    general (non-symmetric) σ: an independent numerical check of g(σ)."""
    for _ in range(20):
        sigma = RNG.normal(size=(2, 2)) * 1e6
        th = RNG.uniform(0, np.pi)
        s = B.band_normal(th)
        a = RNG.normal(size=2)                 # V'' (the y-derivative of l is a⊗s)
        l = np.outer(a, s)
        W = 0.5 * (l - l.T)
        Pdot = W @ sigma - sigma @ W + sigma * np.trace(l) - sigma @ l.T
        np.testing.assert_allclose(B.geometric_matrix(sigma, s) @ a, Pdot @ s,
                                   rtol=1e-12, atol=1e-9)
