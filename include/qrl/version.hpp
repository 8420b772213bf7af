#pragma once
// The version of this qrl, as the build's project(VERSION) says (tests/io/public_headers_test.cpp
// checks that the two agree).
namespace qrl {

inline constexpr int kVersionMajor = 0;
inline constexpr int kVersionMinor = 1;
inline constexpr int kVersionPatch = 0;
// "major.minor.patch".
inline constexpr const char* kVersion = "0.1.0";

}  // namespace qrl
