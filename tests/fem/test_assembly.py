"""Exact box assembly equals scikit-fem's 2x2x2-Gauss assembly (fem_models.assembly)."""
import numpy as np
from skfem import Basis, ElementHex1, ElementVector, asm

from fem_models.conduction import laplace_k, load_f, mass_h
from fem_models.elasticity import elastic_form, thermal_coupling

from fem_test_helpers import box_mesh


def test_box_assembler_matches_skfem():
    rng = np.random.default_rng(0)
    x = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5, 1.5, 4))))
    y = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5, 1.5, 3))))
    z = np.concatenate(([0.0], np.cumsum(rng.uniform(0.1, 1.5, 3))))
    bm = box_mesh(x, y, z)
    A = bm.assembler
    ne = bm.mesh.nelements
    k, lam, mu = (rng.uniform(1, 2, ne) for _ in range(3))
    b = Basis(bm.mesh, ElementHex1(), intorder=2)
    bu = Basis(bm.mesh, ElementVector(ElementHex1()), intorder=2)
    rep = lambda a: np.repeat(a[:, None], b.X.shape[1], 1)  # noqa: E731
    pairs = [
        (asm(laplace_k, b, k=rep(k)), A.laplace(k)),
        (asm(elastic_form, bu, lam=rep(lam), mu=rep(mu)), A.elasticity(lam, mu)),
        (asm(thermal_coupling, b, bu, beta=rep(k)), A.coupling(k)),
        (asm(mass_h, b, h=rep(k)), A.mass(k)),
    ]
    for ref, mine in pairs:
        assert ref.shape == mine.shape
        assert abs(ref - mine).max() <= 1e-13 * abs(ref).max()
    f = asm(load_f, b, f=rep(k))
    assert np.allclose(f, A.load(k), rtol=1e-13, atol=0)


def test_lumped_surrogates_are_psd_with_the_same_kernel():
    """Vertex-quadrature surrogates (preconditioner input): scalar one is the 7-point M-matrix,
    the elastic one is PSD and annihilates the rigid modes."""
    from fem_models.elasticity import rigid_modes
    rng = np.random.default_rng(3)
    x = np.concatenate(([0.0], np.cumsum(rng.uniform(0.1, 1.5, 4))))
    bm = box_mesh(x, x[:4], x[:3])
    A = bm.assembler
    ne = bm.mesh.nelements
    KL = A.laplace(np.ones(ne), lumped=True).toarray()
    off = KL - np.diag(np.diag(KL))
    assert off.max() <= 1e-14 and np.allclose(KL.sum(axis=1), 0, atol=1e-12)
    EL = A.elasticity(rng.uniform(1, 2, ne), rng.uniform(1, 2, ne), lumped=True)
    R = rigid_modes(bm.mesh.p)
    assert abs(EL @ R).max() < 1e-12 * abs(EL).max()
    ev = np.linalg.eigvalsh(EL.toarray())
    assert ev.min() > -1e-12 * ev.max()
    assert np.sum(ev < 1e-10 * ev.max()) == 6  # kernel = the six rigid modes only


def test_elastic_stiffness_leaves_out_roundoff_couplings():
    """One material on a graded box mesh: the x–y (etc.) blocks of neighbouring elements cancel
    in many couplings; the stiffness leaves those round-off sums out (fem_models.assembly.ROUNDOFF)
    and still equals scikit-fem's to 1e-13; the lumped surrogate keeps its full pattern."""
    rng = np.random.default_rng(1)
    x, y, z = (np.concatenate(([0.0], np.cumsum(rng.uniform(0.5, 1.5, n)))) for n in (5, 4, 4))
    bm = box_mesh(x, y, z)
    A = bm.assembler
    ne = bm.mesh.nelements
    lam, mu = np.full(ne, 1.3), np.full(ne, 0.7)
    bu = Basis(bm.mesh, ElementVector(ElementHex1()), intorder=2)
    rep = lambda a: np.repeat(a[:, None], bu.X.shape[1], 1)  # noqa: E731
    ref = asm(elastic_form, bu, lam=rep(lam), mu=rep(mu)).tocsr()
    mine = A.elasticity(lam, mu)
    assert abs(ref - mine).max() <= 1e-13 * abs(ref).max()
    lumped = A.elasticity(lam, mu, lumped=True)   # after the dropped one: the cached layout intact
    pattern = lumped.nnz   # the full node-pair pattern x 9
    assert pattern == 9 * A._pairs()[1].size
    assert abs(lumped - lumped.T).max() <= 1e-15 * abs(lumped).max()
    assert abs(A.elasticity(lam, mu) - mine).max() == 0.0
    assert mine.nnz < 0.95 * pattern
    v = rng.standard_normal(mine.shape[0])
    assert np.abs(ref @ v - mine @ v).max() <= 1e-13 * abs(ref).max() * np.abs(v).sum()
