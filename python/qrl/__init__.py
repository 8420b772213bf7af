"""qrl: effective elastic stiffness of quasi-random lattices and periodic spring networks.

The compiled bindings live in qrl._qrl (python/*.cpp); this package re-exports them and adds the
ASE converters (qrl._ase). Units are those of conventions.md: lengths in d, stiffnesses in c_L,
C and moduli in c_L/d for a generated lattice; the caller's units for a network built from arrays.

    import qrl
    net = qrl.quasi_random_network(cells=5, seed=1)
    result = qrl.static_stiffness(net)          # result.C: 6x6 numpy, Voigt 11 22 33 23 13 12
    moduli = qrl.analyze(result.C)
    ens = qrl.ensemble(cells=5, realizations=4)  # ens["mean"]["nu"], ens["C"] (4, 6, 6)
    atoms = qrl.to_ase(net); qrl.from_ase(atoms) == net

Every solver releases the GIL while it runs, and Ctrl-C stops it (KeyboardInterrupt).
"""
from ._qrl import (  # noqa: F401
    __version__,
    Error,
    InvalidInput,
    UnstableLattice,
    SolverFailure,
    Network,
    StiffnessResult,
    StiffnessDiagnostics,
    StiffnessTimings,
    PaperConstants,
    Moduli,
    quasi_random_network,
    read_network,
    write_network,
    write_lammps_data,
    write_vtk,
    write_extended_xyz,
    static_stiffness,
    analyze,
    dynamic_stiffness,
    nonlinear_stiffness,
    ensemble,
    sweep,
    calibrate,
    fracture,
    MemoryEstimate,
    estimate_memory,
)
from ._ase import to_ase, from_ase  # noqa: F401

# Named qrl.X rather than qrl._qrl.X in tracebacks and reprs: the extension is an implementation detail.
for _name in ("Error", "InvalidInput", "UnstableLattice", "SolverFailure", "Network", "StiffnessResult",
              "StiffnessDiagnostics", "StiffnessTimings", "PaperConstants", "Moduli", "MemoryEstimate"):
    globals()[_name].__module__ = __name__
del _name

__all__ = [
    "Error", "InvalidInput", "UnstableLattice", "SolverFailure", "Network", "StiffnessResult",
    "StiffnessDiagnostics", "StiffnessTimings", "PaperConstants", "Moduli", "quasi_random_network",
    "read_network", "write_network", "write_lammps_data", "write_vtk", "write_extended_xyz",
    "static_stiffness", "analyze", "dynamic_stiffness", "nonlinear_stiffness", "ensemble", "sweep",
    "calibrate", "fracture", "to_ase", "from_ase", "MemoryEstimate", "estimate_memory",
]
