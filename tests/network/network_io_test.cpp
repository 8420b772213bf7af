// The qrl-network v1 reader and writer: bit-exact round trips, the exact text written, and one
// test per kind of malformed file, each checking the line number and what was expected.
#include "qrl/network_io.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "network/network_source.hpp"
#include "qrl/error.hpp"
#include "qrl/network.hpp"

// The largest single allocation made by this test program, to prove that the reader does not
// allocate for the counts a file announces. Replacing the global operator new and delete is
// standard C++; libstdc++'s array and nothrow forms forward to these.
namespace {
std::atomic<std::size_t> largest_allocation{0};
}  // namespace

void* operator new(std::size_t size) {
  std::size_t largest = largest_allocation.load(std::memory_order_relaxed);
  while (size > largest && !largest_allocation.compare_exchange_weak(largest, size)) {
  }
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}

// GCC 12 flags free() after an inlined operator new as mismatched, although both are replaced here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
#pragma GCC diagnostic pop

namespace {

constexpr double kPi = 3.14159265358979323846;

// Lines: 1 header, 2 box, 3 particles, 4-6 positions, 7 bonds, 8-10 bonds, 11 angles, 12 angle.
const char* const kValid =
    "# qrl-network v1\n"
    "box 10 10 10\n"
    "particles 3\n"
    "1 1 1\n"
    "2 1 1\n"
    "1 2 1\n"
    "bonds 3\n"
    "0 1 1 1\n"
    "0 2 1 1\n"
    "1 2 1.4142135623730951 0.70710678118654746\n"
    "angles 1\n"
    "0 1 2 1.5707963267948966 0.5\n";

qrl::Network read(const std::string& text) {
  std::istringstream in(text);
  return qrl::read_network(in, "net.txt");
}

std::string read_error(const std::string& text) {
  try {
    read(text);
  } catch (const qrl::InvalidInput& error) {
    return error.what();
  }
  return "";
}

// kValid with line `number` (1-based) replaced by `replacement` (which may hold several lines,
// or none when empty).
std::string with_line(int number, const std::string& replacement) {
  std::istringstream in(kValid);
  std::string result;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n != number) {
      result += line + "\n";
    } else if (!replacement.empty()) {
      result += replacement + "\n";
    }
  }
  return result;
}

std::string written(const qrl::Network& network) {
  std::ostringstream out;
  qrl::write_network(out, network);
  return out.str();
}

// Bit patterns, so that -0.0 and 0.0 differ.
std::vector<std::uint64_t> bits_of_all_numbers(const qrl::Network& network) {
  std::vector<double> values(network.box().data(), network.box().data() + 3);
  for (const Eigen::Vector3d& x : network.positions())
    values.insert(values.end(), {x.x(), x.y(), x.z()});
  for (const qrl::Bond& b : network.bonds())
    values.insert(values.end(), {b.rest_length, b.stiffness});
  for (const qrl::AngleSpring& a : network.angles())
    values.insert(values.end(), {a.rest_angle, a.stiffness});
  std::vector<std::uint64_t> bits(values.size());
  std::memcpy(bits.data(), values.data(), values.size() * sizeof(double));
  return bits;
}

TEST(NetworkIo, WritesExactlyTheV1Format) {
  qrl::Network network(Eigen::Vector3d(10.0, 10.0, 12.5));
  network.add_particle({0.0, 0.0, 0.0});
  network.add_particle({0.1, 0.0, -1.0});
  network.add_particle({0.0, 1.0, 0.0});
  network.add_bond(0, 1, 1.0, 2.0);
  network.add_angle(0, 1, 2, 1.5, -0.11);
  EXPECT_EQ(written(network),
            "# qrl-network v1\n"
            "box 10 10 12.5\n"
            "particles 3\n"
            "0 0 0\n"
            "0.10000000000000001 0 -1\n"
            "0 1 0\n"
            "bonds 1\n"
            "0 1 1 2\n"
            "angles 1\n"
            "0 1 2 1.5 -0.11\n");
}

TEST(NetworkIo, RoundTripIsBitExactForAwkwardDoubles) {
  qrl::Network network(Eigen::Vector3d(1e5, 3.0000000000000004, 1.0 / 3.0 * 10.0));
  network.add_particle({0.1, 1e-300, -0.0});
  network.add_particle({0.1 + 0.2, 5e-324, 1e-310});  // subnormals
  network.add_particle({99999.999999999985, 1.0, 2.0 / 3.0});
  network.add_particle({-0.12345678901234567, 2.2250738585072014e-308, 1.0});
  network.add_bond(0, 1, 0.2, 1e300);
  network.add_bond(0, 2, 1.4999999999999998, -2.5);
  network.add_bond(1, 2, 1e-300, 0.0);
  network.add_bond(3, 1, 1.0 / 3.0, 1.7976931348623157e308);
  network.add_angle(0, 1, 2, kPi / 3.0, -0.11);
  network.add_angle(1, 0, 3, 2.0943951023931957, 4.9406564584124654e-324);
  network.add_angle(2, 0, 1, 1e-5, 1e-300);

  const std::string text = written(network);
  const qrl::Network back = read(text);
  EXPECT_EQ(back, network);
  EXPECT_EQ(bits_of_all_numbers(back), bits_of_all_numbers(network));
  EXPECT_EQ(written(back), text);
}

TEST(NetworkIo, RoundTripOfALargerNetwork) {
  // Simple cubic 12³ with three bonds per particle and one angle per particle.
  constexpr int n = 12;
  qrl::Network network(Eigen::Vector3d::Constant(1.1 * n));
  const auto index = [](int x, int y, int z) { return ((x % n) * n + y % n) * n + z % n; };
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) network.add_particle(1.1 * Eigen::Vector3d(x, y, z));
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        const int p = index(x, y, z);
        network.add_bond(p, index(x + 1, y, z), 1.1, 1.0 / 1.1);
        network.add_bond(p, index(x, y + 1, z), 1.1, 1.0 / 1.1);
        network.add_bond(p, index(x, y, z + 1), 1.1, 1.0 / 1.1);
        network.add_angle(p, index(x + 1, y, z), index(x, y + 1, z), kPi / 2, 0.1 * p);
      }
  EXPECT_EQ(read(written(network)), network);
}

TEST(NetworkIo, ReadsTheDocumentedExample) {
  const qrl::Network network = read(kValid);
  EXPECT_EQ(network.box(), Eigen::Vector3d(10.0, 10.0, 10.0));
  ASSERT_EQ(network.particle_count(), 3);
  EXPECT_EQ(network.positions()[2], Eigen::Vector3d(1.0, 2.0, 1.0));
  ASSERT_EQ(network.bonds().size(), 3u);
  EXPECT_EQ(network.bonds()[2], (qrl::Bond{1, 2, std::sqrt(2.0), 1.0 / std::sqrt(2.0)}));
  ASSERT_EQ(network.angles().size(), 1u);
  EXPECT_EQ(network.angles()[0], (qrl::AngleSpring{0, 1, 2, kPi / 2, 0.5}));
}

TEST(NetworkIo, HeaderIsOptionalAndCommentsBlankLinesAndCrlfAreSkipped) {
  EXPECT_EQ(read(with_line(1, "")), read(kValid));
  EXPECT_EQ(read(with_line(1, "#qrl-network   v1")), read(kValid));
  EXPECT_EQ(read(with_line(1, "# written by hand")), read(kValid));
  EXPECT_EQ(read(with_line(5, "\n   # a comment\n\t\n2 1 1\n")), read(kValid));
  std::string crlf;
  for (const char c : std::string(kValid))
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(read(crlf), read(kValid));
  EXPECT_EQ(read(with_line(5, "  +2.0\t1e0    +1 ")), read(kValid));
}

TEST(NetworkIo, AcceptsEmptySections) {
  const qrl::Network network = read("box 1 2 3\nparticles 0\nbonds 0\nangles 0\n");
  EXPECT_EQ(network, qrl::Network(Eigen::Vector3d(1.0, 2.0, 3.0)));
}

TEST(NetworkIo, ReadsAFile) {
  const std::string path = std::string(QRL_SOURCE_DIR) + "/data/networks/square.txt";
  const qrl::Network network = qrl::read_network_file(path);
  EXPECT_EQ(network.particle_count(), 4);
  EXPECT_EQ(network.bonds().size(), 6u);
  EXPECT_EQ(network.angles().size(), 4u);
}

// data/networks/fcc-3cells.txt was written by tools/check_network.py --write-fcc, independently of
// qrl: the perfect FCC of conventions §7 with 3 cells, a_cut = 1.9 d.
TEST(NetworkIo, ReadsThePerfectFccReferenceFile) {
  const qrl::Network network =
      qrl::read_network_file(std::string(QRL_SOURCE_DIR) + "/data/networks/fcc-3cells.txt");
  ASSERT_EQ(network.particle_count(), 108);
  ASSERT_EQ(network.bonds().size(), 108u * 21);  // 21 bonds per particle: 42 neighbours
  std::vector<int> bonds_per_particle(108, 0);
  int shell[3] = {0, 0, 0};
  for (const qrl::Bond& bond : network.bonds()) {
    ++bonds_per_particle[bond.i];
    ++bonds_per_particle[bond.j];
    const double r0 = bond.rest_length;
    for (int s = 0; s < 3; ++s) shell[s] += std::abs(r0 - std::sqrt(s + 1.0)) < 1e-12;
    EXPECT_NEAR(bond.stiffness * r0, 1.0, 1e-12);
  }
  for (int count : bonds_per_particle) EXPECT_EQ(count, 42);
  EXPECT_EQ(shell[0], 108 * 12 / 2);
  EXPECT_EQ(shell[1], 108 * 6 / 2);
  EXPECT_EQ(shell[2], 108 * 24 / 2);
}

TEST(NetworkIo, RefusesAMissingFile) {
  try {
    qrl::read_network_file("/nonexistent/net.txt");
    FAIL() << "no error";
  } catch (const qrl::InvalidInput& error) {
    EXPECT_EQ(std::string(error.what()),
              "cannot open network file '/nonexistent/net.txt': No such file or directory");
  }
}

TEST(NetworkIo, RefusesADirectory) {
  try {
    qrl::read_network_file(QRL_SOURCE_DIR);
    FAIL() << "no error";
  } catch (const qrl::InvalidInput& error) {
    EXPECT_EQ(std::string(error.what()),
              "cannot read network file '" QRL_SOURCE_DIR "': it is a directory");
  }
}

TEST(NetworkIo, RefusesAnotherFormatVersion) {
  EXPECT_EQ(read_error(with_line(1, "# qrl-network v2")),
            "net.txt:1: expected the header '# qrl-network v1' (the only version this reader "
            "knows), got '# qrl-network v2'");
  EXPECT_NE(read_error(with_line(1, "\n# qrl-network")).find("net.txt:2: expected the header"),
            std::string::npos);
}

TEST(NetworkIo, RefusesAnEmptyFile) {
  EXPECT_EQ(read_error(""), "net.txt:1: expected 'box Lx Ly Lz', got the end of the file");
  EXPECT_EQ(read_error("# qrl-network v1\n\n"),
            "net.txt:2: expected 'box Lx Ly Lz', got the end of the file");
}

TEST(NetworkIo, RefusesAWrongKeyword) {
  EXPECT_EQ(read_error(with_line(2, "cell 10 10 10")),
            "net.txt:2: expected 'box Lx Ly Lz', got 'cell'");
  EXPECT_EQ(read_error(with_line(3, "atoms 3")),
            "net.txt:3: expected 'particles <count>', got 'atoms'");
  EXPECT_EQ(read_error(with_line(7, "springs 3")),
            "net.txt:7: expected 'bonds <count>', got 'springs'");
  EXPECT_EQ(read_error(with_line(11, "angle 1")),
            "net.txt:11: expected 'angles <count>', got 'angle'");
}

TEST(NetworkIo, RefusesMissingOrExtraFields) {
  EXPECT_EQ(read_error(with_line(2, "box 10 10")),
            "net.txt:2: expected 3 numbers 'Lx Ly Lz' after 'box', got 2");
  EXPECT_EQ(read_error(with_line(3, "particles")),
            "net.txt:3: expected 2 fields 'particles <count>', got 1");
  EXPECT_EQ(read_error(with_line(5, "2 1")),
            "net.txt:5: expected 3 fields 'x y z' for particle 1, got 2");
  EXPECT_EQ(read_error(with_line(5, "2 1 1 0")),
            "net.txt:5: expected 3 fields 'x y z' for particle 1, got 4");
  EXPECT_EQ(read_error(with_line(9, "0 2 1 1 # comment")),
            "net.txt:9: expected 4 fields 'i j r0 k' for bond 1, got 6");
  EXPECT_EQ(read_error(with_line(12, "0 1 2 1.5")),
            "net.txt:12: expected 5 fields 'i j k theta0 kphi' for angle 0, got 4");
}

TEST(NetworkIo, RefusesANonNumber) {
  EXPECT_EQ(read_error(with_line(5, "2 one 1")),
            "net.txt:5: expected a number for y of particle 1, got 'one'");
  EXPECT_EQ(read_error(with_line(8, "0 1 1.5x 1")),
            "net.txt:8: expected a number for rest length r0 of bond 0, got '1.5x'");
  EXPECT_EQ(read_error(with_line(2, "box 10 0x10 10")),
            "net.txt:2: expected a number for box side Ly, got '0x10'");
  EXPECT_EQ(read_error(with_line(12, "0 1 2 1,5 0.5")),
            "net.txt:12: expected a number for rest angle theta0 of angle 0, got '1,5'");
}

TEST(NetworkIo, RefusesNonFiniteNumbersAnywhere) {
  EXPECT_EQ(read_error(with_line(2, "box 10 inf 10")),
            "net.txt:2: expected a finite number within the range of double for box side Ly, got "
            "'inf'");
  EXPECT_EQ(read_error(with_line(4, "1 1 nan")),
            "net.txt:4: expected a finite number within the range of double for z of particle 0, "
            "got 'nan'");
  EXPECT_EQ(read_error(with_line(8, "0 1 1 -Infinity")),
            "net.txt:8: expected a finite number within the range of double for stiffness k of "
            "bond 0, got '-Infinity'");
  EXPECT_EQ(read_error(with_line(12, "0 1 2 1.5 1e999")),
            "net.txt:12: expected a finite number within the range of double for stiffness kphi "
            "of angle 0, got '1e999'");
}

TEST(NetworkIo, RefusesBadCounts) {
  EXPECT_EQ(read_error(with_line(3, "particles -3")),
            "net.txt:3: expected an integer count 0 <= count <= 1000000000 after 'particles', "
            "got '-3'");
  EXPECT_EQ(read_error(with_line(7, "bonds 3.0")),
            "net.txt:7: expected an integer count 0 <= count <= 1000000000 after 'bonds', got "
            "'3.0'");
  EXPECT_EQ(read_error(with_line(11, "angles 1000000000000")),
            "net.txt:11: expected an integer count 0 <= count <= 1000000000 after 'angles', got "
            "'1000000000000'");
  EXPECT_EQ(read_error(with_line(3, "particles 99999999999999999999999")),
            "net.txt:3: expected an integer count 0 <= count <= 1000000000 after 'particles', "
            "got '99999999999999999999999'");
}

TEST(NetworkIo, RefusesAFileThatEndsEarly) {
  EXPECT_EQ(read_error("box 10 10 10\nparticles 5\n1 1 1\n2 1 1\n"),
            "net.txt:4: expected 5 particle lines (announced on line 2), found 2, got the end of "
            "the file");
  EXPECT_EQ(read_error(with_line(7, "bonds 4")),
            "net.txt:11: expected 4 bond lines (announced on line 7), found 3, got 'angles'");
  EXPECT_EQ(read_error(with_line(12, "")),
            "net.txt:11: expected 1 angle line (announced on line 11), found 0, got the end of "
            "the file");
  const std::string without_angles =
      std::string(kValid).substr(0, std::string(kValid).find("angles"));
  EXPECT_EQ(read_error(without_angles),
            "net.txt:10: expected 'angles <count>', got the end of the file");
  EXPECT_EQ(read_error(with_line(11, "")), "net.txt:11: expected 'angles <count>', got '0'");
}

TEST(NetworkIo, RefusesContentAfterTheAngles) {
  EXPECT_EQ(read_error(std::string(kValid) + "\n# fine\n0 1 2 1.5 0.5\n"),
            "net.txt:15: expected the end of the file after the angles section, got '0'");
  EXPECT_EQ(read_error(std::string(kValid) + "bonds 0\n"),
            "net.txt:13: expected the end of the file after the angles section, got 'bonds'");
}

TEST(NetworkIo, RefusesIndicesThatAreNotIntegersInRange) {
  const std::string expected_j = "net.txt:8: expected particle index j of bond 0 to be an integer ";
  EXPECT_EQ(read_error(with_line(8, "0 1.5 1 1")), expected_j + "0 <= j < 3, got '1.5'");
  EXPECT_EQ(read_error(with_line(8, "0 1.0 1 1")), expected_j + "0 <= j < 3, got '1.0'");
  EXPECT_EQ(read_error(with_line(8, "0 1e0 1 1")), expected_j + "0 <= j < 3, got '1e0'");
  EXPECT_EQ(read_error(with_line(8, "0 3 1 1")), expected_j + "0 <= j < 3, got '3'");
  EXPECT_EQ(read_error(with_line(8, "0 -1 1 1")), expected_j + "0 <= j < 3, got '-1'");
  EXPECT_EQ(read_error(with_line(8, "0 4294967297 1 1")),
            expected_j + "0 <= j < 3, got '4294967297'");
  EXPECT_EQ(read_error(with_line(12, "0 1 x 1.5 0.5")),
            "net.txt:12: expected particle index k of angle 0 to be an integer 0 <= k < 3, got "
            "'x'");
}

TEST(NetworkIo, RefusesSpringsThatRepeatAParticle) {
  EXPECT_EQ(read_error(with_line(9, "2 2 1 1")),
            "net.txt:9: expected two different particles in bond 1, got i = j = 2");
  EXPECT_EQ(read_error(with_line(12, "0 1 1 1.5 0.5")),
            "net.txt:12: expected three different particles in angle 0, got i = 0, j = 1, k = 1");
  EXPECT_EQ(read_error(with_line(12, "2 1 2 1.5 0.5")),
            "net.txt:12: expected three different particles in angle 0, got i = 2, j = 1, k = 2");
}

TEST(NetworkIo, RefusesNonPositiveBoxAndRestLength) {
  EXPECT_EQ(read_error(with_line(2, "box 10 10 0")),
            "net.txt:2: expected box side Lz > 0, got '0'");
  EXPECT_EQ(read_error(with_line(8, "0 1 -1 1")),
            "net.txt:8: expected rest length r0 of bond 0 > 0, got '-1'");
}

TEST(NetworkIo, RefusesRestAnglesAtZeroOrPi) {
  for (const char* theta0 : {"0", "-0.5", "3.1415926535897931", "4", "1e-7"}) {
    EXPECT_NE(read_error(with_line(12, std::string("0 1 2 ") + theta0 + " 0.5"))
                  .find("net.txt:12: expected rest angle theta0 of angle 0 in radians with 1e-6 "
                        "< theta0 < pi - 1e-6"),
              std::string::npos)
        << theta0;
  }
}

TEST(NetworkIo, RefusesABoxSmallerThanTwiceTheLongestBond) {
  EXPECT_EQ(read_error(with_line(10, "1 2 5 1")),
            "net.txt:10: expected rest length r0 of bond 2 < 5 (half the smallest box side: the "
            "box must be more than twice the longest bond or angle arm), got 5");
  // The current (minimum-image) length counts too: particle 2 moved to (1, 6.5, 5) is 6.02 from 0
  // (minimum image (0, -4.5, 4)).
  EXPECT_EQ(read_error(with_line(6, "1 6.5 5")),
            "net.txt:9: expected current length of bond 1 < 5 (half the smallest box side: the "
            "box must be more than twice the longest bond or angle arm), got 6.020797289396148");
  // Also in the smallest direction of a non-cubic box.
  EXPECT_NE(read_error(with_line(2, "box 10 10 1.9"))
                .find("net.txt:8: expected rest length r0 "
                      "of bond 0 < 0.95"),
            std::string::npos);
}

TEST(NetworkIo, PrefixesWholeNetworkProblemsWithTheSourceAndTheSpringsLine) {
  EXPECT_EQ(read_error(with_line(9, "1 0 1 1")),
            "net.txt:9: bond 1: joins particles 0 and 1 like bond 0: allowed is one bond per pair");
  EXPECT_EQ(read_error(with_line(6, "3 1 1")),
            "net.txt:12: angle 0: current angle 0 rad: allowed is 1e-6 < angle < pi - 1e-6 (the "
            "gradient is singular at 0 and pi)");
  // Comment and blank lines between the records move the lines, not the records.
  EXPECT_EQ(read_error(with_line(9, "# a comment\n\n1 0 1 1")),
            "net.txt:11: bond 1: joins particles 0 and 1 like bond 0: allowed is one bond per pair");
}

// The line table behind those messages: runs of records on consecutive lines.
TEST(NetworkIo, KnowsTheLineOfEveryRecord) {
  qrl::internal::NetworkLines lines;
  std::istringstream in(with_line(9, "# a comment\n\n0 2 1 1"));
  const qrl::Network network = qrl::internal::read_network(in, "net.txt", lines);
  EXPECT_EQ(lines.line_of("particle", 0), 4);
  EXPECT_EQ(lines.line_of("particle", 2), 6);
  EXPECT_EQ(lines.line_of("bond", 0), 8);
  EXPECT_EQ(lines.line_of("bond", 1), 11);
  EXPECT_EQ(lines.line_of("bond", 2), 12);
  EXPECT_EQ(lines.line_of("angle", 0), 14);
  // Springs the file does not have (added after reading, say) have no line.
  EXPECT_EQ(lines.line_of("bond", 3), 0);
  EXPECT_EQ(lines.line_of("angle", 1), 0);
  EXPECT_EQ(network.bonds().size(), 3u);
}

TEST(NetworkIo, ShortensLongTokensInMessages) {
  const std::string junk(1000, 'z');
  EXPECT_EQ(read_error(with_line(2, junk)),
            "net.txt:2: expected 'box Lx Ly Lz', got '" + junk.substr(0, 40) + "...'");
}

// A file may announce any count up to the cap; storage must follow what is actually read.
TEST(NetworkIo, HugeCountsAllocateNothingAndFailFast) {
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& text :
       {with_line(3, "particles 1000000000000"), with_line(3, "particles 999999999"),
        with_line(7, "bonds 1000000000"), with_line(11, "angles 1000000000")}) {
    largest_allocation = 0;
    EXPECT_FALSE(read_error(text).empty());
    EXPECT_LT(largest_allocation.load(), std::size_t{1} << 16) << text;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

// The refusals listed by issue 8 that the tests above do not already make, each with its line
// (or, for a problem of the whole network found by validate(), the source and the spring).
TEST(NetworkIo, RefusesTheHardeningCases) {
  // Counts far beyond the cap, in every section.
  EXPECT_EQ(read_error(with_line(7, "bonds 1000000000000")),
            "net.txt:7: expected an integer count 0 <= count <= 1000000000 after 'bonds', got "
            "'1000000000000'");
  // Zero-length bonds: a rest length of 0, or two particles at one place.
  EXPECT_EQ(read_error(with_line(8, "0 1 0 1")),
            "net.txt:8: expected rest length r0 of bond 0 > 0, got '0'");
  EXPECT_EQ(read_error(with_line(8, "0 1 -0 1")),
            "net.txt:8: expected rest length r0 of bond 0 > 0, got '-0'");
  EXPECT_NE(read_error(with_line(5, "1 1 1")).find("net.txt:8: bond 0: particles 0 and 1 are at the "
                                                   "same position"),
            std::string::npos);
  // NaN where the tests above have none.
  EXPECT_EQ(read_error(with_line(8, "0 1 nan 1")),
            "net.txt:8: expected a finite number within the range of double for rest length r0 "
            "of bond 0, got 'nan'");
  EXPECT_EQ(read_error(with_line(12, "0 1 2 -nan 0.5")),
            "net.txt:12: expected a finite number within the range of double for rest angle "
            "theta0 of angle 0, got '-nan'");
  EXPECT_EQ(read_error(with_line(2, "box NAN 10 10")),
            "net.txt:2: expected a finite number within the range of double for box side Lx, got "
            "'NAN'");
  // Half the box is the limit itself: just below is read, at it is refused.
  EXPECT_EQ(read_error(with_line(10, "1 2 4.9999999999999991 1")), "");
  EXPECT_NE(read_error(with_line(10, "1 2 5 1")).find("net.txt:10: expected rest length r0 of bond 2 < 5"),
            std::string::npos);
  // Angle arms that coincide: the same particle, or the same direction.
  EXPECT_EQ(read_error(with_line(12, "0 2 2 1.5 0.5")),
            "net.txt:12: expected three different particles in angle 0, got i = 0, j = 2, k = 2");
  EXPECT_NE(read_error(with_line(6, "4 1 1")).find("net.txt:12: angle 0: current angle 0 rad"),
            std::string::npos);
}

}  // namespace
