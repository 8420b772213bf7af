#pragma once
// Internal to the LAMMPS exporter (qrl/export.hpp), visible for its tests.
namespace qrl::internal {

// The value written for a rest angle theta0 (radians): the double d within 4 ulp of theta0·180/π
// whose LAMMPS conversion d/180·π is closest to theta0 (equal to it where possible).
double lammps_degrees(double theta0_radians);

}  // namespace qrl::internal
