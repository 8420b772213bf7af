#pragma once
// Small helpers every layer uses for messages and timings (header only; below geometry, depends on
// nothing of qrl).
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>

namespace qrl::internal {

using Clock = std::chrono::steady_clock;

// Seconds of the steady clock since `start`.
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// v with `digits` significant digits, as printf's %.<digits>g (6: plain %g). Messages use it so
// that a tiny value stays visible, where std::to_string would print -0.000000.
inline std::string significant(double v, int digits = 6) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

// printf into a std::string, whole whatever its length (the library has no fmt): for texts whose
// formats are fixed, as the studies' case names and rows.
[[gnu::format(printf, 1, 2)]] inline std::string printf_text(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int size = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(static_cast<std::size_t>(std::max(size, 0)) + 1, '\0');
  std::vsnprintf(out.data(), out.size(), format, again);
  va_end(again);
  out.resize(static_cast<std::size_t>(std::max(size, 0)));
  return out;
}

// v with `digits` digits after the point, as printf's %.<digits>f.
inline std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The shortest decimal text that reads back as v ("nan" for a value that is not finite): how
// values the user chose (sweep points, calibration targets) are echoed.
inline std::string shortest_text(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  for (int precision = 1; precision < 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", v);  // 17 significant digits read back as any double
  return buf;
}

// A CSV field as RFC 4180 writes it: quoted (a quote doubled) when it holds a comma, quote or
// newline, else as it is.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// The text with every byte outside printable ASCII as \xNN, so that a message or a table never
// sends raw bytes of a file (terminal controls such as ESC and BEL, invalid UTF-8) to the terminal:
// every text read from a file passes here before it is shown.
inline std::string escaped(std::string_view text) {
  static const char* const hex = "0123456789abcdef";
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(ch);
    } else {
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 0xf]);
    }
  }
  return out;
}

// Text of a file as a message quotes it: escaped, in single quotes, shortened to its first
// kMaxQuotedText bytes (and "...") so that a binary file or one enormous line does not flood the
// terminal.
constexpr std::size_t kMaxQuotedText = 40;
inline std::string quoted_text(std::string_view text) {
  if (text.size() <= kMaxQuotedText) return "'" + escaped(text) + "'";
  return "'" + escaped(text.substr(0, kMaxQuotedText)) + "...'";
}

// A log of several lines (a child's stderr) as a message shows it: each line escaped, the line
// breaks kept.
inline std::string escaped_lines(std::string_view text) {
  std::string out;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    out += escaped(text.substr(start, end - start));
    if (end < text.size()) out += '\n';
    start = end + 1;
  }
  return out;
}

// The tail of every options struct's is_valid(why): true when `problem` is empty, else false with
// *why = problem (when why is given).
inline bool valid_unless(const std::string& problem, std::string* why) {
  if (!problem.empty() && why != nullptr) *why = problem;
  return problem.empty();
}

}  // namespace qrl::internal
