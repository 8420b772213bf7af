"""qrl networks to and from ASE, and the exact C of a structure built with ASE."""
import numpy as np
import pytest

import qrl

ase = pytest.importorskip("ase")
from ase.build import bulk  # noqa: E402


def test_round_trip_through_ase_is_exact():
    net = qrl.quasi_random_network(cells=3, seed=5, cphi0=0.1)
    atoms = qrl.to_ase(net)
    assert isinstance(atoms, ase.Atoms) and len(atoms) == net.particle_count
    assert np.all(atoms.pbc) and np.array_equal(np.diag(atoms.cell[:]), net.box)
    assert np.array_equal(atoms.positions, net.positions)
    assert np.array_equal(atoms.info["qrl_bonds"], net.bonds)
    assert qrl.from_ase(atoms) == net


def test_fcc_nearest_neighbour_springs_match_the_closed_form():
    # FCC with central springs k between nearest neighbours only (lattice constant a): the
    # classical result C11 = 2k/a, C12 = C44 = k/a (the Cauchy relation holds for central forces).
    # The perfect lattice is inversion-symmetric, so C is the Born term: exact to round-off.
    a, k = 3.6, 2.5
    atoms = bulk("Cu", "fcc", a=a, cubic=True).repeat((3, 3, 3))
    net = qrl.from_ase(atoms, cutoff=0.85 * a, stiffness=k)  # between a/sqrt(2) and a
    assert net.bond_count == 6 * len(atoms)                 # 12 neighbours, each bond counted once
    C = qrl.static_stiffness(net).C
    expected = np.zeros((6, 6))
    expected[:3, :3] = k / a
    expected[np.arange(3), np.arange(3)] = 2 * k / a
    expected[np.arange(3, 6), np.arange(3, 6)] = k / a
    assert np.max(np.abs(C - expected)) <= 1e-12 * 2 * k / a


def test_a_qrl_lattice_through_ase_gives_its_own_C():
    # Rebuilding the bonds of a generated lattice from its positions (cutoff a_cut = 1.9 d,
    # stiffness c_L d / d_ij) gives the generator's network, hence its C.
    net = qrl.quasi_random_network(cells=3, seed=5)
    rebuilt = qrl.from_ase(qrl.to_ase(net), cutoff=1.9, stiffness=lambda r: 1.0 / r)
    assert rebuilt.bond_count == net.bond_count
    C = qrl.static_stiffness(net, solver="cholmod").C
    again = qrl.static_stiffness(rebuilt, solver="cholmod").C
    assert np.max(np.abs(again - C)) <= 1e-12 * np.max(np.abs(C))


@pytest.mark.parametrize("change, match", [
    (lambda atoms: atoms.set_pbc([True, True, False]), "pbc"),
    (lambda atoms: atoms.set_cell([[10.8, 0.5, 0], [0, 10.8, 0], [0, 0, 10.8]]), "orthogonal"),
])
def test_non_periodic_or_skewed_cells_are_refused(change, match):
    atoms = bulk("Cu", "fcc", a=3.6, cubic=True).repeat((3, 3, 3))
    change(atoms)
    with pytest.raises(qrl.InvalidInput, match=match):
        qrl.from_ase(atoms, cutoff=3.0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(cutoff=-1.0), "cutoff"),
    (dict(cutoff=6.0), "cutoff"),         # over half the 10.8 cell: a pair would be bonded twice
    (dict(cutoff=float("nan")), "cutoff"),
    (dict(cutoff=3.0, stiffness=[1.0, 2.0]), "stiffness"),
    (dict(cutoff=1.0), "no pair"),        # nearest neighbours are 2.55 apart: no bonds at all
    (dict(), "qrl_bonds"),                # no cutoff and no springs stored by to_ase
])
def test_bad_arguments_are_refused(kwargs, match):
    atoms = bulk("Cu", "fcc", a=3.6, cubic=True).repeat((3, 3, 3))
    with pytest.raises(qrl.InvalidInput, match=match):
        qrl.from_ase(atoms, **kwargs)
