"""The Python module against the command-line tool and against bad input (issue 14, groundwork).

Run by ctest (python_basic) with PYTHONPATH=<build>/python and QRL_BINARY_DIR=<build>; by hand:
    PYTHONPATH=build/python QRL_BINARY_DIR=build /usr/bin/python3 -m pytest tests/python
"""
import errno
import json
import os
import subprocess

import numpy as np
import pytest

import qrl

from conftest import relative_difference, tool_path

# A small lattice with angle springs (108 particles): small enough for milliseconds, with every
# spring kind present. 321 unknowns: `auto` picks CHOLMOD, so the tool and the module take the
# same path.
LATTICE = dict(cells=3, seed=7, cphi0=0.1, kdev=0.67)


@pytest.fixture(scope="module")
def network():
    return qrl.quasi_random_network(**LATTICE)


def run_tool(tmp_path, *extra):
    out = tmp_path / "out.json"
    args = [tool_path("qrl-stiffness"), "--cells", str(LATTICE["cells"]), "--seed", str(LATTICE["seed"]),
            "--cphi0", repr(LATTICE["cphi0"]), "--kdev", repr(LATTICE["kdev"]),
            "--realizations", "1", "--json", str(out), "--quiet", *extra]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    return json.loads(out.read_text())["realizations"][0]


@pytest.mark.parametrize("solver", ["auto", "cholmod"])
def test_C_equals_the_tool(tmp_path, network, solver):
    tool = run_tool(tmp_path, "--solver", solver)
    result = qrl.static_stiffness(network, solver=solver)
    assert result.C.shape == (6, 6) and result.C.dtype == np.float64
    assert relative_difference(result.C, np.array(tool["stiffness"])) <= 1e-12
    assert result.diagnostics.solver == tool["diagnostics"]["solver"] == "cholmod"
    assert result.diagnostics.stability == "cholesky"
    assert result.complete
    moduli = qrl.analyze(result.C).as_dict()
    for name in ("C11", "C12", "C44", "K_H", "G_H", "A_U"):
        assert moduli[name] == pytest.approx(tool[name], rel=1e-12, abs=1e-12)
    assert qrl.analyze(result).C11 == pytest.approx(tool["C11"], rel=1e-12)
    assert result.brief_report().startswith(f"C11 {result.paper.C11:.6g} ")
    assert "(cholmod, stability cholesky)" in result.brief_report()


def test_cg_within_its_promise(network):
    exact = qrl.static_stiffness(network, solver="cholmod").C
    result = qrl.static_stiffness(network, solver="cg", cg_tol=1e-6)
    assert result.diagnostics.solver == "cg"
    # The promise is 100*cg_tol^2 = 1e-10 relative (qrl/stiffness.hpp).
    assert relative_difference(result.C, exact) <= 1e-10


def test_numpy_round_trip_is_exact(network):
    arrays = network.to_arrays()
    again = qrl.Network(**arrays)
    assert again == network
    for name, value in again.to_arrays().items():
        assert value.dtype == arrays[name].dtype
        assert np.array_equal(value, arrays[name]), name
    assert arrays["positions"].shape == (network.particle_count, 3)
    assert arrays["bonds"].shape == (network.bond_count, 2)
    assert arrays["angles"].shape == (network.angle_count, 3)
    # Other integer dtypes and a list for the box are accepted and give the same network.
    arrays32 = dict(arrays, bonds=arrays["bonds"].astype(np.int32),
                    angles=arrays["angles"].astype(np.uint16), box=list(arrays["box"]))
    assert qrl.Network(**arrays32) == network


def test_file_round_trip_is_exact(tmp_path, network):
    path = str(tmp_path / "net.qrl")
    qrl.write_network(network, path)
    assert qrl.read_network(path) == network


def test_exporters_write(tmp_path, network):
    for writer, name in ((qrl.write_lammps_data, "net.data"), (qrl.write_vtk, "net.vtk"),
                         (qrl.write_extended_xyz, "net.xyz")):
        path = tmp_path / name
        writer(network, str(path))
        assert path.stat().st_size > 0


def bad(arrays, **changes):
    return dict(arrays, **changes)


def bad_cases(a):
    positions, bonds = a["positions"], a["bonds"]
    nan_positions = positions.copy()
    nan_positions[5, 1] = np.nan
    negative = bonds.copy()
    negative[3, 0] = -1
    too_large = bonds.copy()
    too_large[3, 1] = len(positions)
    wide = np.zeros((len(positions), 6))
    wide[:, ::2] = positions
    duplicate = np.vstack([bonds, bonds[:1]])
    return {
        "positions 2 columns": bad(a, positions=positions[:, :2].copy()),
        "positions 1-d": bad(a, positions=positions.ravel()),
        "positions complex": bad(a, positions=positions.astype(complex)),
        "positions strings": bad(a, positions=positions.astype(str)),
        "positions bool": bad(a, positions=positions > 1),
        "positions nan": bad(a, positions=nan_positions),
        "positions not contiguous": bad(a, positions=wide[:, ::2]),
        "positions Fortran order": bad(a, positions=np.asfortranarray(positions)),
        "positions ragged": bad(a, positions=[[0.0, 1.0, 2.0], [1.0]]),
        "box 2 values": bad(a, box=a["box"][:2]),
        "box zero": bad(a, box=np.array([0.0, 1.0, 1.0])),
        "box inf": bad(a, box=np.array([np.inf, 1.0, 1.0])),
        "bonds float": bad(a, bonds=bonds.astype(float)),
        "bonds 3 columns": bad(a, bonds=np.hstack([bonds, bonds[:, :1]])),
        "bonds negative index": bad(a, bonds=negative),
        "bonds index out of range": bad(a, bonds=too_large),
        "bonds duplicate": bad(a, bonds=duplicate,
                               rest_lengths=np.append(a["rest_lengths"], a["rest_lengths"][0]),
                               bond_stiffness=np.append(a["bond_stiffness"], a["bond_stiffness"][0])),
        "rest_lengths too short": bad(a, rest_lengths=a["rest_lengths"][:-1]),
        "rest_lengths missing": bad(a, rest_lengths=None),
        "rest_lengths negative": bad(a, rest_lengths=-a["rest_lengths"]),
        "bond_stiffness nan": bad(a, bond_stiffness=np.full_like(a["bond_stiffness"], np.nan)),
        "angles 2 columns": bad(a, angles=a["angles"][:, :2].copy()),
        "rest_angles 2-d": bad(a, rest_angles=a["rest_angles"].reshape(-1, 1)),
        "angle data without angles": bad(a, angles=None),
    }


CASES = sorted(bad_cases(qrl.quasi_random_network(**LATTICE).to_arrays()))


@pytest.mark.parametrize("case", CASES)
def test_bad_arrays_raise_invalid_input(network, case):
    arrays = bad_cases(network.to_arrays())[case]
    with pytest.raises(qrl.InvalidInput):
        qrl.Network(**arrays)


def test_exception_hierarchy():
    assert issubclass(qrl.InvalidInput, ValueError)
    assert issubclass(qrl.UnstableLattice, qrl.Error)
    assert issubclass(qrl.SolverFailure, qrl.Error)
    assert issubclass(qrl.Error, RuntimeError)


def test_floppy_network_is_unstable(network):
    a = network.to_arrays()
    floppy = qrl.Network(a["positions"], a["box"], a["bonds"][:10], a["rest_lengths"][:10],
                         a["bond_stiffness"][:10])
    with pytest.raises(qrl.UnstableLattice):
        qrl.static_stiffness(floppy)


def test_unconverged_cg_is_a_solver_failure(network):
    with pytest.raises(qrl.SolverFailure):
        qrl.static_stiffness(network, solver="cg", cg_max_iterations=1)


@pytest.mark.parametrize("options", [dict(solver="lu"), dict(components="some"), dict(cg_tol=0.0),
                                     dict(cg_tol=2.0), dict(cg_max_iterations=0),
                                     dict(ordering="rcm")])
def test_bad_options_raise_invalid_input(network, options):
    with pytest.raises(qrl.InvalidInput):
        qrl.static_stiffness(network, **options)


@pytest.mark.parametrize("parameters", [dict(cells=1), dict(kdev=1.0), dict(seed=-1),
                                        dict(realization=-1), dict(cL=0.0), dict(lmin=2.0)])
def test_bad_lattice_parameters_raise_invalid_input(parameters):
    with pytest.raises(qrl.InvalidInput):
        qrl.quasi_random_network(**dict(LATTICE, **parameters))


def test_default_lmin_follows_a_smaller_acut():
    # Issue 25: as the tools, without angle springs the default lmin (1.7) follows a smaller acut;
    # with them it is refused, and a given lmin is always the user's.
    net = qrl.quasi_random_network(cells=3, acut=1.5)
    assert net == qrl.quasi_random_network(cells=3, acut=1.5, lmin=1.5)
    assert np.array_equal(qrl.ensemble(realizations=1, cells=3, acut=1.5)["C"],
                          qrl.ensemble(realizations=1, cells=3, acut=1.5, lmin=1.5)["C"])
    sweep = qrl.sweep("kdev", [0.5, 0.6], realizations=1, cells=3, acut=1.5)
    assert list(sweep["status"]) == ["stable", "stable"] and sweep["base"]["lmin"] == 1.5
    for call in (lambda: qrl.quasi_random_network(cells=3, acut=1.5, cphi0=0.1),
                 lambda: qrl.quasi_random_network(cells=3, acut=1.5, lmin=1.7),
                 lambda: qrl.sweep("cphi0", [0.0, 0.1], realizations=1, cells=3, acut=1.5)):
        with pytest.raises(qrl.InvalidInput, match="lmin"):
            call()


def test_tiny_kdev_is_generated():
    # Issue 25: from kdev ~1e-170 down the displacement sampler never returned. |u| <= kdev*d/sqrt(2).
    perfect = qrl.quasi_random_network(cells=3, kdev=0.0).positions
    for kdev in (1e-200, 5e-324):
        displaced = qrl.quasi_random_network(cells=3, kdev=kdev).positions
        assert np.max(np.abs(displaced - perfect)) <= kdev


@pytest.mark.parametrize("C", [np.zeros((6, 5)), np.full((6, 6), np.nan), np.eye(6, dtype=complex)])
def test_analyze_refuses_bad_C(C):
    with pytest.raises(qrl.InvalidInput):
        qrl.analyze(C)


def test_analyze_refuses_indefinite_C():
    with pytest.raises(qrl.UnstableLattice):
        qrl.analyze(-np.eye(6))


# Every function of the module that takes a path, with its other arguments (issue 25, item 10).
WRITERS = [qrl.write_network, qrl.write_lammps_data, qrl.write_vtk, qrl.write_extended_xyz]


@pytest.mark.parametrize("writer", WRITERS, ids=lambda w: w.__name__)
def test_paths_are_taken_as_open_takes_them(tmp_path, network, writer):
    # os.PathLike, str and bytes name the same file.
    for path in (tmp_path / "a", str(tmp_path / "b"), os.fsencode(tmp_path / "c")):
        writer(network, path)
    contents = {(tmp_path / name).read_bytes() for name in "abc"}
    assert len(contents) == 1 and len(contents.pop()) > 0
    # A NUL byte would end the C path early: ValueError, as open() raises, and nothing written.
    for path in (str(tmp_path / "z.net") + "\x00.evil", os.fsencode(tmp_path / "z.net") + b"\x00.evil"):
        with pytest.raises(ValueError, match="null byte") as refused:
            writer(network, path)
        assert not isinstance(refused.value, qrl.InvalidInput)
    assert sorted(os.listdir(tmp_path)) == ["a", "b", "c"]
    with pytest.raises(TypeError):
        writer(network, 3)


@pytest.mark.parametrize("writer", WRITERS, ids=lambda w: w.__name__)
def test_a_failed_write_is_an_os_error(tmp_path, network, writer):
    with pytest.raises(FileNotFoundError) as missing:
        writer(network, tmp_path / "no-folder" / "net")
    assert missing.value.filename == str(tmp_path / "no-folder" / "net")
    with pytest.raises(IsADirectoryError):
        writer(network, tmp_path)
    if os.path.exists("/dev/full"):  # every write fails there with ENOSPC
        with pytest.raises(OSError) as full:
            writer(network, "/dev/full")
        assert full.value.errno == errno.ENOSPC


def test_a_refused_write_leaves_the_file_as_it_was(tmp_path, network):
    # The text is made before the file is opened: a writer refusing its input (a mass <= 0)
    # neither creates nor truncates the file.
    target = tmp_path / "net.data"
    target.write_text("earlier contents\n")
    with pytest.raises(qrl.InvalidInput):
        qrl.write_lammps_data(network, target, mass=-1.0)
    assert target.read_text() == "earlier contents\n"
    with pytest.raises(qrl.InvalidInput):
        qrl.write_lammps_data(network, tmp_path / "new.data", mass=0.0)
    assert not (tmp_path / "new.data").exists()


def test_read_network_takes_paths_and_raises_os_errors(tmp_path, network):
    qrl.write_network(network, tmp_path / "net.qrl")
    assert qrl.read_network(tmp_path / "net.qrl") == network
    assert qrl.read_network(os.fsencode(tmp_path / "net.qrl")) == network
    with pytest.raises(FileNotFoundError) as missing:
        qrl.read_network(str(tmp_path / "missing.qrl"))
    assert missing.value.filename == str(tmp_path / "missing.qrl")
    with pytest.raises(IsADirectoryError):
        qrl.read_network(tmp_path)
    with pytest.raises(ValueError, match="null byte"):
        qrl.read_network(str(tmp_path / "net.qrl") + "\x00.evil")
    # What the file holds stays qrl.InvalidInput, naming file and line.
    (tmp_path / "bad.qrl").write_text("box 1 1 1\nparticles x\n")
    with pytest.raises(qrl.InvalidInput, match="bad.qrl:2"):
        qrl.read_network(tmp_path / "bad.qrl")


def test_memory_estimate_asks_cholmods_analysis():
    # N = 4 factorises (CHOLMOD below 3000 unknowns): from the network, the factor's size is the
    # analysis of its Hessian; from the parameters, the fitted law. data/memory_peaks.csv measured
    # 19 740 KB for this run; the library promises +-25 % (tests/stiffness/memory_estimate_test.cpp).
    net = qrl.quasi_random_network(cells=4)
    analysed = qrl.estimate_memory(net)
    assert analysed.cholmod and analysed.factor_analysed and analysed.route == "static, CHOLMOD"
    assert 0 < analysed.factor_bytes < analysed.resident_bytes <= analysed.address_space_bytes
    assert 0.75 <= analysed.resident_bytes / (19740 * 1024) <= 1.25
    law = qrl.estimate_memory(cells=4)
    assert law.cholmod and not law.factor_analysed
    assert 0.75 <= law.resident_bytes / (19740 * 1024) <= 1.25
    cg = qrl.estimate_memory(net, solver="cg")
    assert not cg.cholmod and cg.factor_bytes == 0 and cg.route == "static, CG"
    # Two realizations on two threads: two of everything but the process itself.
    two = qrl.estimate_memory(cells=20, solver="cg", realizations=2, threads=2)
    one = qrl.estimate_memory(cells=20, solver="cg")
    assert two.resident_bytes > 1.8 * one.resident_bytes - 20e6
    assert qrl.estimate_memory(cells=8, method="dynamic").route == "dynamic relaxation"


@pytest.mark.parametrize("arguments", [dict(method="Static"), dict(solver="petsc2"), dict(threads=-1),
                                       dict(realizations=0), dict(cells=0), dict(kdev=1)])
def test_memory_estimate_refuses_bad_arguments(arguments):
    with pytest.raises(qrl.InvalidInput):
        qrl.estimate_memory(**arguments)
