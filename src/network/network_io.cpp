// Reader and writer of the `qrl-network v1` text format (conventions §5).
//
// The reader is the front door for untrusted files. Every record is one line; every refusal names
// "<source>:<line>:", what was expected there and what was found. Decisions:
//   - The `# qrl-network v1` header is optional, but a first comment that names qrl-network with
//     another version is refused rather than misread.
//   - Counts are capped at kMaxCount, and storage grows only with the records actually read, never
//     with the announced count: a file claiming 10^12 particles costs what its real lines cost.
//   - A line is at most kMaxLineLength characters and holds no control byte (NUL and the like):
//     a binary file, or one enormous line, is refused at its first kMaxLineLength bytes instead of
//     being read whole. File text quoted in a message has its non-printable bytes as \xNN.
//   - Numbers are parsed with std::from_chars and written with std::to_chars (%.17g), both locale
//     independent; the whole token must be a number. Indices and counts must be plain integers
//     ("3", not "3.0" or "3e0"); a leading '+' is accepted.
//   - Checks that belong to one record (indices, repeated particles, non-finite or non-positive
//     numbers, rest angles at 0 or pi, a bond or arm too long for the box) are made on its line;
//     validate() then checks the whole network (duplicates, degenerate current geometry) and its
//     message is prefixed with the source and the line of the spring it names (the reader keeps
//     every record's line: network/network_source.hpp).
#include "qrl/network_io.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "common/text.hpp"
#include "network/network_source.hpp"
#include "qrl/error.hpp"

namespace qrl {
namespace {

constexpr std::string_view kFormatName = "qrl-network";
constexpr std::string_view kFormatVersion = "v1";
// Far above any network qrl can solve (10^9 bonds alone take 24 GB), and within the int range of
// particle indices.
constexpr long long kMaxCount = 1'000'000'000;
constexpr double kPi = 3.14159265358979323846;
// As in validate(): angles this close to 0 or π have a singular gradient.
constexpr double kAngleMargin = 1e-6;
// A record is ~80 characters at full precision; comments get fifty times that.
constexpr std::size_t kMaxLineLength = 4096;

// Bytes a text file does not hold: the C0 controls other than whitespace, and DEL.
bool is_control(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f') || c == 0x7f;
}

using internal::escaped;
using internal::quoted_text;

// Shortest text that reads back to the same double, independent of the locale.
std::string number(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Replaces `tokens` by the words of `text` (reusing its storage: this runs once per line).
void split(std::string_view text, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && is_space(text[pos])) ++pos;
    const std::size_t start = pos;
    while (pos < text.size() && !is_space(text[pos])) ++pos;
    if (pos > start) tokens.push_back(text.substr(start, pos - start));
  }
}

bool is_section_keyword(std::string_view token) {
  return token == "box" || token == "particles" || token == "bonds" || token == "angles";
}

// Reads the stream one record (non-blank, non-comment line) at a time and words the errors.
class RecordReader {
 public:
  RecordReader(std::istream& in, const std::string& source) : in_(in), source_(source) {}

  // Advances to the next record; false at the end of the input.
  bool next() {
    while (read_line()) {
      ++line_number_;
      split(line_, tokens_);
      if (tokens_.empty()) continue;
      if (tokens_.front().front() == '#') {
        // Only a comment before anything else can be the header.
        if (!past_header_) check_header();
        past_header_ = true;
        continue;
      }
      past_header_ = true;
      return true;
    }
    if (in_.bad()) fail("expected readable input", "a read error");
    tokens_.clear();
    return false;
  }

  const std::vector<std::string_view>& tokens() const { return tokens_; }
  long long line_number() const { return line_number_; }

  // Throws "<source>:<line>: <expected>, got <got>".
  [[noreturn]] void fail(const std::string& expected, const std::string& got) const {
    throw InvalidInput(source_ + ":" + std::to_string(std::max(line_number_, 1LL)) + ": " +
                       expected + ", got " + got);
  }

 private:
  // Reads the next line into line_ (without its '\n'); false at the end of the input. Refuses a
  // line longer than kMaxLineLength or holding a control byte after reading at most
  // kMaxLineLength + 1 bytes of it.
  bool read_line() {
    std::array<char, kMaxLineLength + 2> buffer;
    in_.getline(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto extracted = static_cast<std::size_t>(in_.gcount());
    if (extracted == 0) return false;  // the end, or a failed stream (even "\n" extracts 1)
    const bool too_long = in_.fail() && !in_.eof() && !in_.bad();
    // Stored: all but the extracted '\n', if one was.
    const std::size_t stored = too_long || in_.eof() ? extracted : extracted - 1;
    const std::string_view text(buffer.data(), std::min(stored, buffer.size() - 1));
    const auto control = std::find_if(text.begin(), text.end(), [](char c) {
      return is_control(static_cast<unsigned char>(c));
    });
    if (control != text.end()) {
      ++line_number_;
      fail("expected text (a qrl-network v1 file)",
           "the byte " + escaped(std::string_view(&*control, 1)) + " at column " +
               std::to_string(control - text.begin() + 1) + " (binary data?)");
    }
    if (too_long || text.size() > kMaxLineLength) {
      ++line_number_;
      fail("expected a line of at most " + std::to_string(kMaxLineLength) + " characters",
           "a longer one starting " + quoted_text(text));
    }
    line_.assign(text);
    return !in_.bad();
  }

  void check_header() const {
    // The comment's words, with the '#' split off even when it touches the first word.
    std::string_view text = line_;
    text.remove_prefix(text.find('#') + 1);
    std::vector<std::string_view> words;
    split(text, words);
    if (words.empty() || words.front() != kFormatName) return;
    if (words.size() != 2 || words[1] != kFormatVersion) {
      fail("expected the header '# qrl-network v1' (the only version this reader knows)",
           quoted_text(std::string_view(line_)));
    }
  }

  std::istream& in_;
  const std::string& source_;
  std::string line_;
  std::vector<std::string_view> tokens_;
  long long line_number_ = 0;
  bool past_header_ = false;
};

// Names a field of one record in messages, e.g. "j of bond 3" or, without a kind, just the
// name; built only when a check fails.
struct Field {
  const char* name;
  const char* kind = nullptr;
  long long index = 0;
  std::string text() const {
    if (kind == nullptr) return name;
    return std::string(name) + " of " + kind + " " + std::to_string(index);
  }
};

// Drops the leading '+' of "+1.5" or "+3", which from_chars does not take but people write.
std::string_view without_plus(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' &&
      (std::isdigit(static_cast<unsigned char>(token[1])) || token[1] == '.')) {
    token.remove_prefix(1);
  }
  return token;
}

bool parse_integer(std::string_view token, long long& value) {
  const std::string_view digits = without_plus(token);
  const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  return result.ec == std::errc() && result.ptr == digits.data() + digits.size();
}

class NetworkParser {
 public:
  NetworkParser(std::istream& in, const std::string& source, internal::NetworkLines& lines)
      : reader_(in, source), lines_(lines) {}

  Network parse() {
    read_box();
    read_particles();
    read_bonds();
    read_angles();
    if (reader_.next()) {
      reader_.fail("expected the end of the file after the angles section",
                   quoted_text(reader_.tokens().front()));
    }
    return std::move(network_);
  }

 private:
  // The next record, which must start with `keyword`; `form` is how the line should look.
  void expect_section(const char* keyword, const std::string& form) {
    if (!reader_.next()) reader_.fail("expected '" + form + "'", "the end of the file");
    const auto& tokens = reader_.tokens();
    if (tokens.front() != keyword) reader_.fail("expected '" + form + "'", quoted_text(tokens.front()));
  }

  long long read_count(const char* keyword) {
    const std::string form = std::string(keyword) + " <count>";
    expect_section(keyword, form);
    const auto& tokens = reader_.tokens();
    if (tokens.size() != 2) {
      reader_.fail("expected 2 fields '" + form + "'", std::to_string(tokens.size()));
    }
    long long count = 0;
    if (!parse_integer(tokens[1], count) || count < 0 || count > kMaxCount) {
      reader_.fail("expected an integer count 0 <= count <= " + std::to_string(kMaxCount) +
                       " after '" + keyword + "'",
                   quoted_text(tokens[1]));
    }
    section_line_ = reader_.line_number();
    return count;
  }

  // Advances to record `index` of a section of `count` records with `fields` fields each.
  void next_record(const char* kind, long long index, long long count, std::size_t fields,
                   const char* form) {
    const auto too_few = [&](const std::string& got) {
      reader_.fail("expected " + std::to_string(count) + " " + kind +
                       (count == 1 ? " line" : " lines") + " (announced on line " +
                       std::to_string(section_line_) + "), found " + std::to_string(index),
                   got);
    };
    if (!reader_.next()) too_few("the end of the file");
    const auto& tokens = reader_.tokens();
    if (is_section_keyword(tokens.front())) too_few(quoted_text(tokens.front()));
    if (tokens.size() != fields) {
      reader_.fail("expected " + std::to_string(fields) + " fields '" + form + "' for " + kind +
                       " " + std::to_string(index),
                   std::to_string(tokens.size()));
    }
  }

  double finite_number(std::string_view token, const Field& field) const {
    const std::string_view digits = without_plus(token);
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (result.ec == std::errc::invalid_argument || result.ptr != digits.data() + digits.size()) {
      reader_.fail("expected a number for " + field.text(), quoted_text(token));
    }
    if (result.ec != std::errc() || !std::isfinite(value)) {
      reader_.fail("expected a finite number within the range of double for " + field.text(),
                   quoted_text(token));
    }
    return value;
  }

  double positive_number(std::string_view token, const Field& field) const {
    const double value = finite_number(token, field);
    if (!(value > 0.0)) reader_.fail("expected " + field.text() + " > 0", quoted_text(token));
    return value;
  }

  int particle_index(std::string_view token, const Field& field) const {
    long long index = 0;
    if (!parse_integer(token, index) || index < 0 || index >= network_.particle_count()) {
      reader_.fail("expected particle index " + field.text() + " to be an integer 0 <= " +
                       field.name + " < " + std::to_string(network_.particle_count()),
                   quoted_text(token));
    }
    return static_cast<int>(index);
  }

  // conventions §5: the box must be at least twice the longest bond, so that every minimum image is
  // unique; a length of exactly half the box side is already ambiguous.
  void check_within_half_box(double length, const Field& field) const {
    const double half_box = 0.5 * network_.box().minCoeff();
    if (!(length < half_box)) {
      reader_.fail("expected " + field.text() + " < " + number(half_box) +
                       " (half the smallest box side: the box must be more than twice the "
                       "longest bond or angle arm)",
                   number(length));
    }
  }

  double current_length(int from, int to) const {
    const auto& x = network_.positions();
    // stableNorm: a plain norm squares first and overflows for lengths beyond ~1e154.
    return network_.minimum_image(x[to] - x[from]).stableNorm();
  }

  void read_box() {
    expect_section("box", "box Lx Ly Lz");
    const auto& tokens = reader_.tokens();
    if (tokens.size() != 4) {
      reader_.fail("expected 3 numbers 'Lx Ly Lz' after 'box'", std::to_string(tokens.size() - 1));
    }
    static const char* const names[] = {"box side Lx", "box side Ly", "box side Lz"};
    Eigen::Vector3d box;
    for (int c = 0; c < 3; ++c) box[c] = positive_number(tokens[c + 1], {names[c]});
    network_ = Network(box);
  }

  void read_particles() {
    const long long count = read_count("particles");
    for (long long p = 0; p < count; ++p) {
      next_record("particle", p, count, 3, "x y z");
      const auto& tokens = reader_.tokens();
      const Eigen::Vector3d x(finite_number(tokens[0], {"x", "particle", p}),
                              finite_number(tokens[1], {"y", "particle", p}),
                              finite_number(tokens[2], {"z", "particle", p}));
      network_.add_particle(x);
      internal::NetworkLines::record(lines_.particles, reader_.line_number());
    }
  }

  void read_bonds() {
    const long long count = read_count("bonds");
    for (long long b = 0; b < count; ++b) {
      next_record("bond", b, count, 4, "i j r0 k");
      const auto& tokens = reader_.tokens();
      const int i = particle_index(tokens[0], {"i", "bond", b});
      const int j = particle_index(tokens[1], {"j", "bond", b});
      if (i == j) {
        reader_.fail("expected two different particles in bond " + std::to_string(b),
                     "i = j = " + std::to_string(i));
      }
      const double rest_length = positive_number(tokens[2], {"rest length r0", "bond", b});
      const double stiffness = finite_number(tokens[3], {"stiffness k", "bond", b});
      check_within_half_box(rest_length, {"rest length r0", "bond", b});
      check_within_half_box(current_length(i, j), {"current length", "bond", b});
      network_.add_bond(i, j, rest_length, stiffness);
      internal::NetworkLines::record(lines_.bonds, reader_.line_number());
    }
  }

  void read_angles() {
    const long long count = read_count("angles");
    for (long long a = 0; a < count; ++a) {
      next_record("angle", a, count, 5, "i j k theta0 kphi");
      const auto& tokens = reader_.tokens();
      const int vertex = particle_index(tokens[0], {"i", "angle", a});
      const int arm1 = particle_index(tokens[1], {"j", "angle", a});
      const int arm2 = particle_index(tokens[2], {"k", "angle", a});
      if (vertex == arm1 || vertex == arm2 || arm1 == arm2) {
        reader_.fail("expected three different particles in angle " + std::to_string(a),
                     "i = " + std::to_string(vertex) + ", j = " + std::to_string(arm1) +
                         ", k = " + std::to_string(arm2));
      }
      const double rest_angle = finite_number(tokens[3], {"rest angle theta0", "angle", a});
      if (!(rest_angle > kAngleMargin && rest_angle < kPi - kAngleMargin)) {
        reader_.fail("expected rest angle theta0 of angle " + std::to_string(a) +
                         " in radians with 1e-6 < theta0 < pi - 1e-6 (the gradient is singular "
                         "at 0 and pi)",
                     quoted_text(tokens[3]));
      }
      const double stiffness = finite_number(tokens[4], {"stiffness kphi", "angle", a});
      check_within_half_box(current_length(vertex, arm1), {"length of arm j", "angle", a});
      check_within_half_box(current_length(vertex, arm2), {"length of arm k", "angle", a});
      network_.add_angle(vertex, arm1, arm2, rest_angle, stiffness);
      internal::NetworkLines::record(lines_.angles, reader_.line_number());
    }
  }

  RecordReader reader_;
  internal::NetworkLines& lines_;
  Network network_;
  long long section_line_ = 0;
};

// Builds the output one line at a time from space-separated fields. std::to_chars is locale
// independent; precision 17 in general format is printf's %.17g and reads back bit for bit.
class LineWriter {
 public:
  explicit LineWriter(std::ostream& out) : out_(out) {}

  LineWriter& word(std::string_view text) {
    separate();
    line_.append(text);
    return *this;
  }
  LineWriter& integer(long long value) { return convert(value); }
  LineWriter& real(double value) { return convert(value, std::chars_format::general, 17); }
  void end_line() {
    line_.push_back('\n');
    out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
    line_.clear();
  }

 private:
  void separate() {
    if (!line_.empty()) line_.push_back(' ');
  }

  template <typename T, typename... Format>
  LineWriter& convert(T value, Format... format) {
    std::array<char, 32> buffer{};
    const auto result =
        std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, format...);
    separate();
    line_.append(buffer.data(), result.ptr);
    return *this;
  }

  std::ostream& out_;
  std::string line_;
};

}  // namespace

namespace internal {

Network read_network(std::istream& in, const std::string& source, NetworkLines& lines) {
  lines = NetworkLines{};
  Network network = NetworkParser(in, source, lines).parse();
  try {
    validate(network);
  } catch (const NetworkItemError& error) {
    throw InvalidInput(located_message(source, lines, error));
  } catch (const InvalidInput& error) {
    throw InvalidInput(source + ": " + error.what());
  }
  return network;
}

Network read_network_file(const std::string& path, NetworkLines& lines) {
  std::ifstream in(path);
  if (!in) {
    throw InvalidInput("cannot open network file '" + path + "': " + std::strerror(errno));
  }
  // A directory opens like a file on Linux and fails only at the first read.
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) {
    throw InvalidInput("cannot read network file '" + path + "': it is a directory");
  }
  return read_network(in, path, lines);
}

}  // namespace internal

Network read_network(std::istream& in, const std::string& source) {
  internal::NetworkLines lines;
  return internal::read_network(in, source, lines);
}

Network read_network_file(const std::string& path) {
  internal::NetworkLines lines;
  return internal::read_network_file(path, lines);
}

void write_network(std::ostream& out, const Network& network) {
  LineWriter write(out);
  write.word("#").word(kFormatName).word(kFormatVersion).end_line();
  const Eigen::Vector3d& box = network.box();
  write.word("box").real(box.x()).real(box.y()).real(box.z()).end_line();
  write.word("particles").integer(network.particle_count()).end_line();
  for (const Eigen::Vector3d& x : network.positions()) {
    write.real(x.x()).real(x.y()).real(x.z()).end_line();
  }
  write.word("bonds").integer(static_cast<long long>(network.bonds().size())).end_line();
  for (const Bond& bond : network.bonds()) {
    write.integer(bond.i).integer(bond.j).real(bond.rest_length).real(bond.stiffness).end_line();
  }
  write.word("angles").integer(static_cast<long long>(network.angles().size())).end_line();
  for (const AngleSpring& angle : network.angles()) {
    write.integer(angle.vertex)
        .integer(angle.arm1)
        .integer(angle.arm2)
        .real(angle.rest_angle)
        .real(angle.stiffness)
        .end_line();
  }
  if (!out) throw Error("write_network: writing the network failed");
}

}  // namespace qrl
