"""Ensembles, sweeps, calibration and the two cross-checks from Python, each against the tool that
runs the same computation (the numbers must be the same to round-off: one code path) and against
the exact static C (the cross-checks, to the accuracy their methods promise)."""
import csv
import io
import subprocess

import numpy as np
import pytest

import qrl

from conftest import relative_difference, run_json, tool_path

# 108 particles with angle springs: every spring kind, milliseconds per solve.
LATTICE = dict(cells=3, seed=7, cphi0=0.1, kdev=0.67)
CLI = ["--cells", "3", "--seed", "7", "--cphi0", "0.1", "--kdev", "0.67"]


def test_ensemble_equals_the_tool(tmp_path):
    tool = run_json(tmp_path, "qrl-stiffness", *CLI, "--realizations", "3")
    ens = qrl.ensemble(realizations=3, **LATTICE)
    assert ens["C"].shape == (3, 6, 6) and ens["C_mean"].shape == (6, 6)
    for r in range(3):
        # 1e-12: the same solver path on the same network gives the same bits; the bound leaves
        # room only for the JSON's decimal text (round-trip precision, ~1e-16).
        assert relative_difference(ens["C"][r], np.array(tool["realizations"][r]["stiffness"])) <= 1e-12
    assert relative_difference(ens["C_mean"], np.array(tool["stiffness_mean"])) <= 1e-12
    for name in ("C11", "C12", "C44", "eta", "nu", "E", "A_U"):
        assert ens["mean"][name] == pytest.approx(tool["mean"][name], rel=1e-12)
        assert ens["sem"][name] == pytest.approx(tool["sem"][name], rel=1e-9, abs=1e-15)
        assert ens["values"][name].shape == (3,)
        assert np.mean(ens["values"][name]) == pytest.approx(ens["mean"][name], rel=1e-12)
    assert list(ens["particles"]) == [r["counts"]["particles"] for r in tool["realizations"]]
    assert all(e <= 1e-10 for e in ens["error_estimate"])


def test_ensemble_does_not_depend_on_threads():
    one = qrl.ensemble(realizations=3, threads=1, **LATTICE)
    two = qrl.ensemble(realizations=3, threads=2, **LATTICE)
    assert np.array_equal(one["C"], two["C"])  # bit-identical: results are placed by index


def test_sweep_equals_the_tool(tmp_path):
    out = tmp_path / "sweep.csv"
    subprocess.run([tool_path("qrl-sweep"), "--param", "cphi0", "--values", "0,0.1,0.2",
                    "--cells", "3", "--seed", "7", "--realizations", "2", "--csv", str(out), "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    sweep = qrl.sweep("cphi0", [0.0, 0.1, 0.2], realizations=2, cells=3, seed=7)
    assert sweep["parameter"] == "cphi0" and list(sweep["values"]) == [0.0, 0.1, 0.2]
    assert sweep["status"] == [row["status"] for row in rows] == ["stable"] * 3
    for q in ("C11", "C12", "C44", "eta", "nu", "E", "A_U"):
        tool = np.array([float(row[q + "_mean"]) for row in rows])
        # The CSV has 10 significant digits (studies/sweep_csv.cpp): rounding <= 5e-10 relative.
        assert relative_difference(sweep["mean"][q], tool) <= 1e-9
    assert sweep["C_mean"].shape == (3, 6, 6)
    # nu falls with the angular stiffness (the paper's Fig. 4).
    assert sweep["mean"]["nu"][0] > sweep["mean"]["nu"][1] > sweep["mean"]["nu"][2]


def test_sweep_records_unstable_points():
    # Strongly negative angle springs make the lattice unstable: recorded, not raised.
    sweep = qrl.sweep("cphi0", [0.0, -1.0], realizations=1, cells=3, seed=7)
    assert sweep["status"] == ["stable", "unstable"]
    assert sweep["message"][1] != "" and np.isnan(sweep["mean"]["nu"][1])
    assert np.all(np.isnan(sweep["C_mean"][1]))


def test_calibrate_equals_the_tool(tmp_path):
    args = dict(nu=0.22, cells=3, realizations=2, seed=3)
    tool = run_json(tmp_path, "qrl-calibrate", "--nu", "0.22", "--cells", "3", "--realizations", "2",
                    "--seed", "3")
    result = qrl.calibrate(**args)
    calibration = tool["calibration"]
    assert result["converged"] and result["branch"] == calibration["branch"] == "cphi0"
    assert result["lattice"]["cphi0"] == pytest.approx(tool["cphi0"], rel=1e-12)
    assert result["nu"]["mean"] == pytest.approx(calibration["achieved"]["nu"]["mean"], rel=1e-12)
    assert abs(result["nu"]["mean"] - 0.22) <= 1e-4  # the default nu_tolerance
    assert result["command"] == calibration["command"]
    assert len(result["evaluations"]) == len(calibration["evaluations"])


def test_calibrate_refuses_an_unreachable_target():
    with pytest.raises(qrl.InvalidInput, match="reachable"):
        qrl.calibrate(nu=0.499, cells=3, realizations=1)


@pytest.fixture(scope="module")
def network():
    return qrl.quasi_random_network(**LATTICE)


@pytest.fixture(scope="module")
def exact(network):
    return qrl.static_stiffness(network, solver="cholmod").C


def test_nonlinear_agrees_with_static(network, exact):
    r = qrl.nonlinear_stiffness(network, load_cases="all")
    assert r["C"].shape == (6, 6) and r["measured"] == [0, 1, 2, 3, 4, 5]
    # Central differences at eps = 1e-4: O(eps^2) = 1e-8 from the nonlinearity plus the
    # minimiser's error estimate (both relative to max|C|); 10x margin on their sum.
    assert relative_difference(r["C"], exact) <= 10 * (1e-8 + r["error_estimate"])
    assert r["solver_error"] <= 1e-5 and len(r["solves"]) == 24  # 6 strains at ±ε and ±2ε


def test_nonlinear_paper_cases_invent_nothing(network, exact):
    r = qrl.nonlinear_stiffness(network)  # load_cases="paper": columns 1 and 6 only
    assert r["measured"] == [0, 5]
    assert np.all(np.isnan(r["C"][:, 1:5]))
    measured = r["C"][:, [0, 5]]
    assert relative_difference(measured, exact[:, [0, 5]]) <= 10 * (1e-8 + r["error_estimate"])
    assert r["paper"]["C11"] == pytest.approx(r["C"][0, 0], rel=1e-15)


def test_dynamic_equals_the_tool_and_agrees_with_static(tmp_path, network, exact):
    # The tool's time-step and friction scales for a generated lattice: c_L and 1 - k_dev.
    r = qrl.dynamic_stiffness(network, bond_stiffness=1.0, dmin_over_d=1 - LATTICE["kdev"],
                              strain=1e-4, tolerance=1e-6)
    tool = run_json(tmp_path, "qrl-stiffness", *CLI, "--realizations", "1", "--method", "dynamic",
                    "--tol", "1e-6")
    columns = np.array(tool["realizations"][0]["stiffness"], dtype=float)  # null: not measured
    assert relative_difference(r["C"][:, [0, 5]], columns[:, [0, 5]]) <= 1e-12
    # One-sided differences: O(eps) = 1e-4 relative from the springs' nonlinearity, plus the
    # stopping tolerance; 10x margin.
    assert relative_difference(r["C"][:, [0, 5]], exact[:, [0, 5]]) <= 10 * (1e-4 + 1e-6)
    assert r["total_steps"] == sum(run["steps"] for run in r["runs"]) > 0


@pytest.mark.parametrize("call, match", [
    (lambda n: qrl.dynamic_stiffness(n, strain=0.5), "strain"),
    (lambda n: qrl.dynamic_stiffness(n, load_cases="some"), "load_cases"),
    (lambda n: qrl.nonlinear_stiffness(n, formulation="newton"), "formulation"),
    (lambda n: qrl.nonlinear_stiffness(n, strain=-1.0), "strain"),
    (lambda n: qrl.ensemble(realizations=0, cells=3), "realizations"),
    (lambda n: qrl.ensemble(threads=-1, cells=3), "threads"),
    (lambda n: qrl.ensemble(cells=3, seed=-1), "seed"),
    (lambda n: qrl.sweep("temperature", [1.0, 2.0], cells=3), "temperature"),
    (lambda n: qrl.sweep("kdev", [0.5, 0.4, 0.6], cells=3), "monotone"),
    (lambda n: qrl.sweep("kdev", [0.5, float("nan")], cells=3), "finite"),
    (lambda n: qrl.calibrate(nu=0.7, cells=3), "nu"),
])
def test_bad_options_raise_invalid_input(network, call, match):
    with pytest.raises(qrl.InvalidInput, match=match):
        call(network)


def test_fracture_equals_the_tool(tmp_path):
    out = tmp_path / "events.csv"
    subprocess.run([tool_path("qrl-fracture"), *CLI, "--direction", "1,1,0", "--max-breaks", "50",
                    "--csv", str(out), "--quiet"], check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    net = qrl.quasi_random_network(**LATTICE)
    r = qrl.fracture(net, direction=[1, 1, 0], max_breaks=50)
    assert r["stop_reason"] == "max breaks" and len(r["bond"]) == len(rows) == 50
    assert list(r["bond"]) == [int(row["bond"]) for row in rows]
    # The CSV has round-trip precision (%.17g): the same numbers.
    assert np.array_equal(r["stress_m"], [float(row["stress_m"]) for row in rows])
    assert r["strength"] == max(r["stress_m"])
    # Any finite scale of a direction is that direction (issue 25: 1e-160 and 1e154 were not).
    # Powers of two (|m|^2 underflows to 0, overflows to inf), so the very same bits.
    for tiny_or_huge in ([2.0**-570, 2.0**-570, 0], [2.0**520, 2.0**520, 0]):
        scaled = qrl.fracture(net, direction=tiny_or_huge, max_breaks=50)
        assert scaled["direction"] == r["direction"]
        assert np.array_equal(scaled["stress_m"], r["stress_m"])
    with pytest.raises(qrl.InvalidInput, match="direction"):
        qrl.fracture(net, direction=[0, 0, 0])
    with pytest.raises(qrl.InvalidInput, match="load"):
        qrl.fracture(net, load="shear")
    # Issue 26: max breaks is not failure; stop_at="peak" keeps the strength of the run to failure.
    assert r["failed"] is False
    failure = qrl.fracture(net, direction=[1, 1, 0])
    peak = qrl.fracture(net, direction=[1, 1, 0], stop_at="peak")
    assert failure["failed"] is True and peak["stop_reason"] == "past peak" and peak["failed"] is False
    assert f"failed after {len(failure['bond'])} breaks (modulus)" in failure["brief_report"]
    assert "stopped after 50 breaks, not failed (max breaks)" in r["brief_report"]
    assert peak["strength"] == failure["strength"] and peak["peak_event"] == failure["peak_event"]
    assert len(peak["bond"]) < len(failure["bond"])
    with pytest.raises(qrl.InvalidInput, match="stop_at"):
        qrl.fracture(net, stop_at="crack")
