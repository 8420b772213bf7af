// The LAMMPS, extended-XYZ and VTK writers. The LAMMPS file is parsed back and its numbers are put
// through LAMMPS's own formulas (bond_style harmonic E = K(r − r0)², angle_style harmonic
// E = K(θ − θ0)² with θ0 read in degrees and converted as LAMMPS converts it, the forces as
// bond_harmonic.cpp / angle_harmonic.cpp compute them); energy and forces must equal the
// network's own (mechanics/energy.hpp: ½k(r − r0)², ½kφ(θ − θ0)²) at randomly perturbed positions.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "export/export_lammps.hpp"
#include "qrl/export.hpp"
#include "mechanics/energy.hpp"
#include "mechanics/random_network.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"

namespace {

constexpr double kLammpsPi = 3.14159265358979323846;  // LAMMPS's MY_PI

// ---------------------------------------------------------------------------------------------
// A LAMMPS data file as read_data sees it (only what the writer uses).
struct LammpsData {
  std::map<std::string, long> counts;  // "atoms", "bonds", "angles", "atom types", ...
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  std::map<int, double> masses;
  std::map<int, std::pair<double, double>> bond_coeffs;   // type -> (K, r0)
  std::map<int, std::pair<double, double>> angle_coeffs;  // type -> (K, theta0 in degrees)
  std::string atoms_style;                                // the comment after "Atoms #"
  std::vector<Eigen::Vector3d> x;                         // by atom ID − 1
  std::vector<int> molecule, atom_type;
  struct Bond { int type, a, b; };
  struct Angle { int type, a, b, c; };
  std::vector<Bond> bonds;
  std::vector<Angle> angles;
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

double real(const std::string& s) { return std::strtod(s.c_str(), nullptr); }
int integer(const std::string& s) { return std::atoi(s.c_str()); }

LammpsData parse_lammps(const std::string& text) {
  LammpsData data;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // title
  std::string section;
  const std::set<std::string> sections = {"Masses", "Bond Coeffs", "Angle Coeffs", "Atoms", "Bonds", "Angles"};
  while (std::getline(in, line)) {
    const auto w = words(line);
    if (w.empty()) continue;
    std::string keyword;
    for (const auto& s : w) keyword += (keyword.empty() ? "" : " ") + s;
    if (sections.count(keyword) != 0) {
      section = keyword;
      if (section == "Atoms") {
        const auto hash = line.find('#');
        if (hash != std::string::npos) {
          std::istringstream c(line.substr(hash + 1));
          c >> data.atoms_style;
        }
      }
      continue;
    }
    if (section.empty()) {  // header
      if (w.size() == 4 && w[2].size() == 3 && w[3].size() == 3 && w[2][1] == 'l' && w[3][1] == 'h') {
        const int c = w[2][0] - 'x';
        data.lo[c] = real(w[0]);
        data.hi[c] = real(w[1]);
      } else {
        std::string what;
        for (std::size_t i = 1; i < w.size(); ++i) what += (i > 1 ? " " : "") + w[i];
        data.counts[what] = std::atol(w[0].c_str());
      }
    } else if (section == "Masses") {
      data.masses[integer(w[0])] = real(w[1]);
    } else if (section == "Bond Coeffs") {
      data.bond_coeffs[integer(w[0])] = {real(w[1]), real(w[2])};
    } else if (section == "Angle Coeffs") {
      data.angle_coeffs[integer(w[0])] = {real(w[1]), real(w[2])};
    } else if (section == "Atoms") {
      EXPECT_EQ(w.size(), 6u) << line;
      const int id = integer(w[0]);
      if (static_cast<int>(data.x.size()) < id) {
        data.x.resize(static_cast<std::size_t>(id));
        data.molecule.resize(static_cast<std::size_t>(id));
        data.atom_type.resize(static_cast<std::size_t>(id));
      }
      data.molecule[static_cast<std::size_t>(id - 1)] = integer(w[1]);
      data.atom_type[static_cast<std::size_t>(id - 1)] = integer(w[2]);
      data.x[static_cast<std::size_t>(id - 1)] = {real(w[3]), real(w[4]), real(w[5])};
    } else if (section == "Bonds") {
      EXPECT_EQ(integer(w[0]), static_cast<int>(data.bonds.size()) + 1);
      data.bonds.push_back({integer(w[1]), integer(w[2]) - 1, integer(w[3]) - 1});
    } else if (section == "Angles") {
      EXPECT_EQ(integer(w[0]), static_cast<int>(data.angles.size()) + 1);
      data.angles.push_back({integer(w[1]), integer(w[2]) - 1, integer(w[3]) - 1, integer(w[4]) - 1});
    }
  }
  return data;
}

// Energy and forces of the parsed file at positions x, computed as LAMMPS computes them.
struct EnergyForces {
  double energy = 0;
  std::vector<Eigen::Vector3d> force;
};

EnergyForces lammps_energy(const LammpsData& data, const std::vector<Eigen::Vector3d>& x) {
  const Eigen::Vector3d L = data.hi - data.lo;
  const auto closest = [&](Eigen::Vector3d d) {  // Domain::minimum_image
    for (int c = 0; c < 3; ++c) {
      if (std::abs(d[c]) > 0.5 * L[c]) d[c] -= L[c] * std::round(d[c] / L[c]);
    }
    return d;
  };
  EnergyForces out;
  out.force.assign(x.size(), Eigen::Vector3d::Zero());
  for (const auto& b : data.bonds) {  // bond_harmonic.cpp
    const auto [K, r0] = data.bond_coeffs.at(b.type);
    const Eigen::Vector3d del = closest(x[static_cast<std::size_t>(b.a)] - x[static_cast<std::size_t>(b.b)]);
    const double r = del.norm();
    const double dr = r - r0;
    const double rk = K * dr;
    const double fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
    out.energy += rk * dr;
    out.force[static_cast<std::size_t>(b.a)] += fbond * del;
    out.force[static_cast<std::size_t>(b.b)] -= fbond * del;
  }
  for (const auto& a : data.angles) {  // angle_harmonic.cpp; atom b is the vertex
    const auto [K, theta0_degrees] = data.angle_coeffs.at(a.type);
    const double theta0 = theta0_degrees / 180.0 * kLammpsPi;
    const Eigen::Vector3d d1 = closest(x[static_cast<std::size_t>(a.a)] - x[static_cast<std::size_t>(a.b)]);
    const Eigen::Vector3d d2 = closest(x[static_cast<std::size_t>(a.c)] - x[static_cast<std::size_t>(a.b)]);
    const double rsq1 = d1.squaredNorm(), rsq2 = d2.squaredNorm();
    const double r1 = std::sqrt(rsq1), r2 = std::sqrt(rsq2);
    double c = d1.dot(d2) / (r1 * r2);
    c = std::clamp(c, -1.0, 1.0);
    double s = std::sqrt(1.0 - c * c);
    if (s < 0.001) s = 0.001;
    s = 1.0 / s;
    const double dtheta = std::acos(c) - theta0;
    const double tk = K * dtheta;
    out.energy += tk * dtheta;
    const double aa = -2.0 * tk * s;
    const double a11 = aa * c / rsq1, a12 = -aa / (r1 * r2), a22 = aa * c / rsq2;
    const Eigen::Vector3d f1 = a11 * d1 + a12 * d2;
    const Eigen::Vector3d f3 = a22 * d2 + a12 * d1;
    out.force[static_cast<std::size_t>(a.a)] += f1;
    out.force[static_cast<std::size_t>(a.b)] -= f1 + f3;
    out.force[static_cast<std::size_t>(a.c)] += f3;
  }
  return out;
}

std::string lammps_text(const qrl::Network& network, double mass = 1.0) {
  std::ostringstream out;
  qrl::write_lammps_data(out, network, mass);
  return out.str();
}

qrl::Network quasi_random(double kdev, double cphi0, int cells = 3, std::uint64_t seed = 7) {
  qrl::QrlParameters p;
  p.cells = cells;
  p.kdev = kdev;
  p.c_phi0 = cphi0;
  p.L_min = 1.7;
  p.seed = seed;
  return qrl::make_quasi_random_network(p, 0);
}

// The energy and forces of the network itself, from the library's mechanics, and through the
// written LAMMPS file, at the same positions: reference + u, u uniform in [−amplitude, amplitude]³.
//
// Tolerance: positions, K = k/2 (exact) and r0 survive %.17g bit for bit; θ0 survives the degree
// conversion bit for bit or within a few ulp (≈ 1e-15 rad); the two codes evaluate r and θ with
// different operation orders (acos of the cosine here, the library's formula there), each exact
// to a few ulp, ≈ 1e-15/sin θ for angles. Relative to springs deformed by ~amplitude these are
// ~1e-13 of the energy and forces; 1e-10 leaves a margin of 1000 and still catches any wrong
// factor (½ vs 1), unit (degrees vs radians) or atom order (vertex not in the middle).
void expect_same_energy(const qrl::Network& network, double amplitude, std::uint64_t seed) {
  const LammpsData data = parse_lammps(lammps_text(network));
  ASSERT_EQ(static_cast<int>(data.x.size()), network.particle_count());
  ASSERT_EQ(data.bonds.size(), network.bonds().size());
  ASSERT_EQ(data.angles.size(), network.angles().size());

  qrl::test::Uniform uniform(seed);
  std::vector<Eigen::Vector3d> u(data.x.size());
  for (auto& v : u) v = {uniform(-amplitude, amplitude), uniform(-amplitude, amplitude), uniform(-amplitude, amplitude)};

  std::vector<Eigen::Vector3d> x_lammps(data.x.size());
  for (std::size_t p = 0; p < data.x.size(); ++p) x_lammps[p] = data.x[p] + u[p];
  const EnergyForces lmp = lammps_energy(data, x_lammps);

  const qrl::internal::SpringSystem system = qrl::internal::make_spring_system(network);
  Eigen::VectorXd x = qrl::internal::reference_coordinates(network);
  for (std::size_t p = 0; p < u.size(); ++p) x.segment<3>(3 * static_cast<Eigen::Index>(p)) += u[p];
  Eigen::VectorXd gradient;
  const Eigen::Matrix3d box = network.box().asDiagonal();
  const double energy = qrl::internal::evaluate_energy(system, box, x, &gradient).energy;

  ASSERT_GT(energy, 0.0);
  EXPECT_NEAR(lmp.energy, energy, 1e-10 * energy);
  Eigen::VectorXd force(gradient.size());
  for (std::size_t p = 0; p < u.size(); ++p) force.segment<3>(3 * static_cast<Eigen::Index>(p)) = lmp.force[p];
  EXPECT_TRUE(qrl::test::close_relative(force, -gradient, 1e-10));
}

// ---------------------------------------------------------------------------------------------

TEST(LammpsExport, QuasiRandomLatticeWithAnglesReproducesEnergyAndForces) {
  const qrl::Network network = quasi_random(0.67, 1.0);
  ASSERT_GT(network.angles().size(), 0u);
  expect_same_energy(network, 0.03, 1);
}

TEST(LammpsExport, QuasiRandomLatticeWithNegativeAngleStiffness) {
  expect_same_energy(quasi_random(0.5, -0.11), 0.03, 2);
}

TEST(LammpsExport, QuasiRandomLatticeWithoutAngles) {
  const qrl::Network network = quasi_random(0.67, 0.0);
  ASSERT_EQ(network.angles().size(), 0u);
  expect_same_energy(network, 0.03, 3);
}

TEST(LammpsExport, HandMadeNetworkNotAtRestAcrossTheBoundary) {
  // Rest values off the current ones (energy even without perturbation), stiffnesses of both
  // signs, particles shifted so that many bonds and angle arms cross the boundary.
  qrl::test::RandomNetworkOptions options;
  options.particles = 120;
  options.box = {6.1, 6.5, 5.9};  // rest lengths up to 1.2 × cutoff must stay below half the box
  options.angles = 80;
  options.seed = 5;
  const qrl::Network network = qrl::test::translated(qrl::test::random_network(options), {2.1, 0.3, 4.4});
  expect_same_energy(network, 0.02, 4);
}

TEST(LammpsExport, StressFreeLatticeHasZeroEnergyAndForce) {
  const qrl::Network network = quasi_random(0.67, 1.0);
  const LammpsData data = parse_lammps(lammps_text(network));
  const EnergyForces lmp = lammps_energy(data, data.x);
  // Each spring's deviation is round-off of a length or angle (~1e-16), its energy its square.
  EXPECT_LT(lmp.energy, 1e-25);
  double largest = 0;
  for (const auto& f : lmp.force) largest = std::max(largest, f.cwiseAbs().maxCoeff());
  EXPECT_LT(largest, 1e-12);
}

TEST(LammpsExport, HeaderSectionsAndConventions) {
  const qrl::Network network = quasi_random(0.67, 1.0);
  const LammpsData data = parse_lammps(lammps_text(network, 2.5));
  EXPECT_EQ(data.atoms_style, "angle");
  EXPECT_EQ(data.counts.at("atoms"), network.particle_count());
  EXPECT_EQ(data.counts.at("bonds"), static_cast<long>(network.bonds().size()));
  EXPECT_EQ(data.counts.at("angles"), static_cast<long>(network.angles().size()));
  EXPECT_EQ(data.counts.at("atom types"), 1);
  EXPECT_EQ(data.counts.at("bond types"), static_cast<long>(data.bond_coeffs.size()));
  EXPECT_EQ(data.counts.at("angle types"), static_cast<long>(data.angle_coeffs.size()));
  EXPECT_EQ(data.lo, Eigen::Vector3d::Zero());
  EXPECT_EQ(data.hi, network.box());
  ASSERT_EQ(data.masses.size(), 1u);
  EXPECT_EQ(data.masses.at(1), 2.5);
  for (std::size_t p = 0; p < data.x.size(); ++p) {
    EXPECT_EQ(data.x[p], network.positions()[p]) << "particle " << p;  // bit for bit
    EXPECT_EQ(data.molecule[p], 1);
    EXPECT_EQ(data.atom_type[p], 1);
  }
  // Bond coefficients: K = k/2 and r0, exactly; the atoms of each bond as in the network.
  for (std::size_t b = 0; b < data.bonds.size(); ++b) {
    const qrl::Bond& bond = network.bonds()[b];
    const auto [K, r0] = data.bond_coeffs.at(data.bonds[b].type);
    EXPECT_EQ(K, 0.5 * bond.stiffness);
    EXPECT_EQ(r0, bond.rest_length);
    EXPECT_EQ(data.bonds[b].a, bond.i);
    EXPECT_EQ(data.bonds[b].b, bond.j);
  }
  // Angles: vertex in the middle; θ0 in degrees converts back to the rest angle within 1 ulp
  // (bit for bit for about 3 in 4: no double does better for the others).
  int exact = 0;
  for (std::size_t a = 0; a < data.angles.size(); ++a) {
    const qrl::AngleSpring& s = network.angles()[a];
    EXPECT_EQ(data.angles[a].a, s.arm1);
    EXPECT_EQ(data.angles[a].b, s.vertex);
    EXPECT_EQ(data.angles[a].c, s.arm2);
    const auto [K, degrees] = data.angle_coeffs.at(data.angles[a].type);
    EXPECT_EQ(K, 0.5 * s.stiffness);
    const double back = degrees / 180.0 * kLammpsPi;
    const double ulp = std::nextafter(s.rest_angle, 4.0) - s.rest_angle;
    EXPECT_LE(std::abs(back - s.rest_angle), ulp);
    exact += back == s.rest_angle;
  }
  EXPECT_GE(exact, 0.7 * static_cast<double>(data.angles.size()));
  // In a quasi-random lattice every distinct (r0, k) is its own type.
  std::set<std::pair<double, double>> distinct;
  for (const qrl::Bond& b : network.bonds()) distinct.insert({b.rest_length, b.stiffness});
  EXPECT_EQ(data.bond_coeffs.size(), distinct.size());
}

TEST(LammpsExport, OneTypePerDistinctSpring) {
  // A simple cubic lattice at half-integer sites: every axis bond has exactly r0 = 1, k = 1 and
  // every face diagonal r0 = √2 (the same double), k = 0.5, so two bond types; angles at the
  // corners of the axis pairs, 90° with kphi 0.25: one angle type.
  const int n = 3;
  qrl::Network network(Eigen::Vector3d(n, n, n));
  const auto id = [&](int x, int y, int z) { return ((x % n) * n + (y % n)) * n + (z % n); };
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) network.add_particle({x + 0.5, y + 0.5, z + 0.5});
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        const int i = id(x, y, z);
        network.add_bond(i, id(x + 1, y, z), 1.0, 1.0);
        network.add_bond(i, id(x, y + 1, z), 1.0, 1.0);
        network.add_bond(i, id(x, y, z + 1), 1.0, 1.0);
        network.add_bond(i, id(x + 1, y + 1, z), std::sqrt(2.0), 0.5);
        network.add_angle(i, id(x + 1, y, z), id(x, y + 1, z), kLammpsPi / 2, 0.25);
      }
  const LammpsData data = parse_lammps(lammps_text(network));
  EXPECT_EQ(data.counts.at("bond types"), 2);
  EXPECT_EQ(data.counts.at("angle types"), 1);
  EXPECT_EQ(data.bond_coeffs.at(1), std::make_pair(0.5, 1.0));
  EXPECT_EQ(data.bond_coeffs.at(2), std::make_pair(0.25, std::sqrt(2.0)));
  EXPECT_EQ(data.angle_coeffs.at(1), std::make_pair(0.125, 90.0));
  expect_same_energy(network, 0.05, 6);
}

TEST(LammpsExport, NoAngleSectionWithoutAngles) {
  // The perfect FCC without angle springs: atom_style bond, no angle counts or sections. Its
  // rest lengths are the three shells d, √2 d, √3 d up to round-off of the site coordinates, and
  // types are distinct doubles, so a few types per shell.
  qrl::QrlParameters p;
  p.cells = 3;
  p.kdev = 0.0;
  p.c_phi0 = 0.0;
  const qrl::Network network = qrl::make_quasi_random_network(p, 0);
  const std::string text = lammps_text(network);
  const LammpsData data = parse_lammps(text);
  EXPECT_EQ(data.atoms_style, "bond");
  EXPECT_EQ(data.counts.count("angles"), 0u);
  EXPECT_EQ(data.counts.count("angle types"), 0u);
  EXPECT_EQ(text.find("Angle"), std::string::npos);
  EXPECT_LT(data.counts.at("bond types"), 30);
  for (const auto& [type, coeffs] : data.bond_coeffs) {
    const double r0 = coeffs.second;
    const double shell = std::min({std::abs(r0 - 1), std::abs(r0 - std::sqrt(2.0)), std::abs(r0 - std::sqrt(3.0))});
    EXPECT_LT(shell, 1e-14) << "type " << type << " r0 " << r0;
    EXPECT_NEAR(coeffs.first, 0.5 / r0, 1e-15);  // K = c_L d / (2 r0)
  }
}

TEST(LammpsExport, DegreesRoundTripThroughLammpsConversion) {
  qrl::test::Uniform uniform(11);
  int exact = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const double theta = uniform(1e-3, kLammpsPi - 1e-3);
    const double back = qrl::internal::lammps_degrees(theta) / 180.0 * kLammpsPi;
    EXPECT_LE(std::abs(back - theta), std::nextafter(theta, 4.0) - theta) << theta;
    exact += back == theta;
  }
  // Measured: 77 % of the angles have a double that converts back exactly (searching ±64 ulp
  // finds no more); the writer finds all of them.
  EXPECT_GE(exact, 7 * n / 10);
  EXPECT_EQ(qrl::internal::lammps_degrees(kLammpsPi / 2) / 180.0 * kLammpsPi, kLammpsPi / 2);
}

TEST(LammpsExport, RefusesBadMassAndInvalidNetwork) {
  const qrl::Network network = quasi_random(0.67, 0.0);
  std::ostringstream out;
  EXPECT_THROW(qrl::write_lammps_data(out, network, 0.0), qrl::InvalidInput);
  EXPECT_THROW(qrl::write_lammps_data(out, network, std::nan("")), qrl::InvalidInput);
  qrl::Network bad(Eigen::Vector3d(4, 4, 4));
  bad.add_particle({0, 0, 0});
  bad.add_bond(0, 1, 1.0, 1.0);  // index out of range
  EXPECT_THROW(qrl::write_lammps_data(out, bad), qrl::InvalidInput);
  EXPECT_THROW(qrl::write_extended_xyz(out, bad), qrl::InvalidInput);
  EXPECT_THROW(qrl::write_vtk(out, bad), qrl::InvalidInput);
}

// ---------------------------------------------------------------------------------------------

TEST(XyzExport, ParticlesLatticeAndCoordination) {
  const qrl::Network network = quasi_random(0.67, 0.0);
  std::ostringstream out;
  qrl::write_extended_xyz(out, network);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(std::atoi(line.c_str()), network.particle_count());
  std::getline(in, line);
  std::ostringstream lattice;
  lattice.precision(17);
  lattice << "Lattice=\"" << network.box().x() << " 0 0 0 " << network.box().y() << " 0 0 0 "
          << network.box().z() << "\"";
  EXPECT_NE(line.find(lattice.str()), std::string::npos) << line;
  EXPECT_NE(line.find("Properties=species:S:1:pos:R:3:coordination:I:1"), std::string::npos) << line;
  EXPECT_NE(line.find("pbc=\"T T T\""), std::string::npos) << line;
  long coordination = 0;
  for (int p = 0; p < network.particle_count(); ++p) {
    ASSERT_TRUE(std::getline(in, line));
    const auto w = words(line);
    ASSERT_EQ(w.size(), 5u) << line;
    EXPECT_EQ(w[0], "X");
    EXPECT_EQ(Eigen::Vector3d(real(w[1]), real(w[2]), real(w[3])), network.positions()[static_cast<std::size_t>(p)]);
    coordination += integer(w[4]);
  }
  EXPECT_EQ(coordination, 2 * static_cast<long>(network.bonds().size()));
  EXPECT_FALSE(std::getline(in, line) && !words(line).empty());

  std::ostringstream plain;
  qrl::write_extended_xyz(plain, network, false);
  EXPECT_NE(plain.str().find("Properties=species:S:1:pos:R:3 pbc"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------

TEST(VtkExport, EveryBondIsALineOfItsLength) {
  qrl::test::RandomNetworkOptions options;
  options.particles = 120;
  options.box = {6.1, 6.5, 5.9};
  options.angles = 0;
  options.seed = 9;
  const qrl::Network network = qrl::test::translated(qrl::test::random_network(options), {2.1, 0.3, 4.4});
  std::ostringstream out;
  const auto counts = qrl::write_vtk(out, network);

  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# vtk DataFile Version 3.0");
  std::getline(in, line);  // title
  std::getline(in, line);
  EXPECT_EQ(line, "ASCII");
  std::getline(in, line);
  EXPECT_EQ(line, "DATASET POLYDATA");
  std::string keyword, type;
  int points = 0;
  in >> keyword >> points >> type;
  EXPECT_EQ(keyword, "POINTS");
  EXPECT_EQ(type, "double");
  EXPECT_EQ(points, counts.points);
  std::vector<Eigen::Vector3d> x(static_cast<std::size_t>(points));
  for (auto& p : x) in >> p.x() >> p.y() >> p.z();
  long lines = 0, size = 0;
  in >> keyword >> lines >> size;
  EXPECT_EQ(keyword, "LINES");
  ASSERT_EQ(lines, static_cast<long>(network.bonds().size()));
  EXPECT_EQ(size, 3 * lines);
  int crossing = 0;
  for (const qrl::Bond& b : network.bonds()) {
    int two = 0, i = 0, j = 0;
    in >> two >> i >> j;
    EXPECT_EQ(two, 2);
    EXPECT_EQ(i, b.i);
    const Eigen::Vector3d plain = network.positions()[static_cast<std::size_t>(b.j)] - network.positions()[static_cast<std::size_t>(b.i)];
    const Eigen::Vector3d image = network.minimum_image(plain);
    if (image == plain) {
      EXPECT_EQ(j, b.j);
    } else {
      EXPECT_GE(j, network.particle_count());
      ++crossing;
    }
    EXPECT_NEAR((x[static_cast<std::size_t>(j)] - x[static_cast<std::size_t>(i)]).norm(), image.norm(), 1e-13);
  }
  EXPECT_GT(crossing, 0);
  EXPECT_EQ(crossing, counts.image_points);
  EXPECT_EQ(points, network.particle_count() + crossing);
  // The data arrays follow with the right sizes.
  const std::string rest = out.str();
  EXPECT_NE(rest.find("POINT_DATA " + std::to_string(points)), std::string::npos);
  EXPECT_NE(rest.find("SCALARS image int 1"), std::string::npos);
  EXPECT_NE(rest.find("CELL_DATA " + std::to_string(lines)), std::string::npos);
  EXPECT_NE(rest.find("SCALARS rest_length double 1"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The tool's options write realization 0 exactly as the writers do (when qrl-stiffness is built).

TEST(ExportCli, WritesRealizationZero) {
  const std::string tool = std::string(QRL_BINARY_DIR) + "/qrl-stiffness";
  if (!std::ifstream(tool).good()) GTEST_SKIP() << tool << " not built";
  const std::string dir = std::string(QRL_BINARY_DIR) + "/export_cli_test";
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
  const std::string command = "'" + tool + "' -q --cells 3 --kdev 0.67 --cphi0 1 --lmin 1.7 --seed 3 " +
                              "--realizations 2 --mass 2 --write-lammps '" + dir + "/n.data' --write-xyz '" + dir +
                              "/n.xyz' --write-vtk '" + dir + "/n.vtk' --write-network '" + dir + "/n.net' > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  qrl::QrlParameters p;
  p.cells = 3;
  p.kdev = 0.67;
  p.c_phi0 = 1;
  p.L_min = 1.7;
  p.seed = 3;
  const qrl::Network network = qrl::make_quasi_random_network(p, 0);
  EXPECT_EQ(qrl::read_network_file(dir + "/n.net"), network);
  EXPECT_EQ(slurp(dir + "/n.data"), lammps_text(network, 2.0));
  std::ostringstream xyz, vtk;
  qrl::write_extended_xyz(xyz, network);
  qrl::write_vtk(vtk, network);
  EXPECT_EQ(slurp(dir + "/n.xyz"), xyz.str());
  EXPECT_EQ(slurp(dir + "/n.vtk"), vtk.str());
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
