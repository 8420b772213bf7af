"""qrl from Python in a few lines: a lattice, its exact C and moduli, and nu against c_phi0.
Run from the repository after tools/setup.sh:  PYTHONPATH=build/python python3 examples/python_quickstart.py"""
import matplotlib
matplotlib.use("Agg")  # writes a file; no display needed
import matplotlib.pyplot as plt
import numpy as np
import qrl

net = qrl.quasi_random_network(cells=10, kdev=0.67, seed=1)  # 4000 particles, bonds only
result = qrl.static_stiffness(net)
print(net)
print("C (c_L/d), Voigt 11 22 33 23 13 12:\n", np.array2string(result.C, precision=4, suppress_small=True))
print("error estimate %.1e (%s, stability: %s)" % (result.diagnostics.error_estimate,
                                                   result.diagnostics.solver, result.diagnostics.stability))
m = qrl.analyze(result)
print("C11 %.4f  C12 %.4f  C44 %.4f  eta %.4f  E %.4f  nu %.4f" % (m.C11, m.C12, m.C44, m.eta, m.E, m.nu))

cphi0 = np.linspace(0.0, 0.5, 6)  # angular stiffness, c_L d^2
sweep = qrl.sweep("cphi0", cphi0, cells=6, realizations=3)
plt.errorbar(cphi0, sweep["mean"]["nu"], yerr=sweep["sem"]["nu"], marker="o", capsize=3)
plt.xlabel(r"$c_{\varphi 0}$ / ($c_L d^2$)")
plt.ylabel(r"Poisson's ratio $\nu$")
plt.title("QRL, k_dev = 0.67, N = 6, 3 realizations")
plt.savefig("nu_vs_cphi0.png", dpi=120)
print("wrote nu_vs_cphi0.png:", np.round(sweep["mean"]["nu"], 4))
