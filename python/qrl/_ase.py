"""qrl networks to and from ASE (the Atomic Simulation Environment).

to_ase(network) gives an ase.Atoms with the periodic box as its cell and the springs in
atoms.info; from_ase(atoms, cutoff, stiffness) builds a stress-free bond network of any periodic
structure (every pair closer than cutoff bonded at its current length), so that the exact relaxed
C of one's own packing is one static_stiffness call away. ASE is imported only when these run.
"""
import numpy as np

from ._qrl import InvalidInput, Network

# The keys of atoms.info that to_ase writes and from_ase(atoms) reads back: Network()'s arguments.
SPRING_KEYS = ("bonds", "rest_lengths", "bond_stiffness", "angles", "rest_angles", "angle_stiffness")
_PREFIX = "qrl_"


def to_ase(network, symbol="X"):
    """The network as ase.Atoms: positions (length), cell = diag(box), pbc = True, every particle
    the chemical symbol `symbol` (default 'X', ASE's dummy atom; e.g. 'Ar' for viewers that need
    an element). The springs are in atoms.info as numpy arrays under 'qrl_bonds',
    'qrl_rest_lengths', 'qrl_bond_stiffness', 'qrl_angles', 'qrl_rest_angles',
    'qrl_angle_stiffness' (from_ase(atoms) reads them back: an exact round trip)."""
    import ase

    arrays = network.to_arrays()
    atoms = ase.Atoms(symbols=[symbol] * network.particle_count, positions=arrays["positions"],
                      cell=np.diag(arrays["box"]), pbc=True)
    for key in SPRING_KEYS:
        atoms.info[_PREFIX + key] = arrays[key]
    return atoms


def _orthogonal_box(atoms):
    if not np.all(atoms.pbc):
        raise InvalidInput("atoms.pbc = %s: qrl networks are periodic in x, y and z "
                           "(set atoms.pbc = True)" % (list(atoms.pbc),))
    cell = np.asarray(atoms.cell[:], dtype=float)
    box = np.diag(cell).copy()
    off = cell - np.diag(box)
    if np.any(box <= 0) or np.max(np.abs(off)) > 1e-12 * np.max(np.abs(box)):
        raise InvalidInput("atoms.cell must be orthogonal, along x, y, z with positive sides (qrl's "
                           "periodic box); got %s" % (cell.tolist(),))
    return box


def from_ase(atoms, cutoff=None, stiffness=1.0):
    """A qrl.Network from ase.Atoms with an orthogonal periodic cell.

    cutoff     None: the springs stored by to_ase in atoms.info (an exact round trip). A length > 0:
               bond every pair of atoms closer than cutoff (minimum image; cutoff < half the
               smallest cell side, so each pair is bonded once) with its current distance as the
               rest length: the network is stress-free in the given configuration.
    stiffness  bond stiffness k (energy / length^2): a number for all bonds, an array with one
               value per bond (in the order of the returned network's bonds), or a function of the
               rest lengths (a numpy array) returning the stiffnesses, e.g. lambda r: 1 / r for
               qrl's c_ij = c_L d / d_ij.

    Raises qrl.InvalidInput for a non-periodic or non-orthogonal cell, a bad cutoff, a stiffness of
    the wrong shape, or a network that fails qrl's checks (e.g. an atom with no bonds).
    """
    box = _orthogonal_box(atoms)
    positions = np.ascontiguousarray(atoms.get_positions(), dtype=float)
    if cutoff is None:
        missing = [k for k in SPRING_KEYS if _PREFIX + k not in atoms.info]
        if missing:
            raise InvalidInput("from_ase(atoms) without a cutoff needs the springs that to_ase stores "
                               "in atoms.info; missing: " + ", ".join(_PREFIX + k for k in missing))
        springs = {k: atoms.info[_PREFIX + k] for k in SPRING_KEYS}
        return Network(positions=positions, box=box, **springs)

    cutoff = float(cutoff)
    if not (np.isfinite(cutoff) and 0 < cutoff < 0.5 * box.min()):
        raise InvalidInput("cutoff = %r, expected 0 < cutoff < %r (half the smallest cell side, so "
                           "that the minimum image is the only one)" % (cutoff, 0.5 * box.min()))
    from ase.neighborlist import neighbor_list

    i, j, distance = neighbor_list("ijd", atoms, cutoff)
    keep = (i < j) & (distance < cutoff)
    bonds = np.stack([i[keep], j[keep]], axis=1).astype(np.int64)
    rest = np.ascontiguousarray(distance[keep], dtype=float)
    if len(rest) == 0:
        raise InvalidInput("cutoff = %r: no pair of atoms is closer than that (no bonds)" % cutoff)
    order = np.lexsort((bonds[:, 1], bonds[:, 0]))  # by (i, j): the same network whatever ASE's order
    bonds, rest = np.ascontiguousarray(bonds[order]), rest[order]
    if callable(stiffness):
        k = np.asarray(stiffness(rest.copy()), dtype=float)
    else:
        k = np.asarray(stiffness, dtype=float)
    if k.ndim == 0:
        k = np.full(len(rest), float(k))
    if k.shape != rest.shape:
        raise InvalidInput("stiffness: %d values for %d bonds (give one number, one per bond, or a "
                           "function of the rest lengths)" % (k.size, len(rest)))
    return Network(positions=positions, box=box, bonds=bonds, rest_lengths=rest,
                   bond_stiffness=np.ascontiguousarray(k))
