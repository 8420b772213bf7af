// gnuplot_quoted: any text becomes one gnuplot single-quoted string, inside which gnuplot
// substitutes nothing (no `command`, no @macro) and which no character can end early; gnuplot's
// log of a failed run is shown escaped.
#include "app/gnuplot.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "qrl/error.hpp"

namespace {

using qrl::internal::gnuplot_quoted;

TEST(GnuplotQuoted, DoublesQuotesAndBlanksControlCharacters) {
  EXPECT_EQ(gnuplot_quoted(""), "''");
  EXPECT_EQ(gnuplot_quoted("plain text, 1.5 d"), "'plain text, 1.5 d'");
  EXPECT_EQ(gnuplot_quoted("a'b"), "'a''b'");
  EXPECT_EQ(gnuplot_quoted("''"), "''''''");
  // Double quotes, backslashes, backquotes and @ are plain characters in single quotes.
  EXPECT_EQ(gnuplot_quoted("\"`touch x` @m \\"), "'\"`touch x` @m \\'");
  // A newline would end the command: every control character becomes a space.
  EXPECT_EQ(gnuplot_quoted("a\nb\rc\td\x01" "e\x7f"), "'a b c d e '");
  // UTF-8 passes through.
  EXPECT_EQ(gnuplot_quoted("η ± σ"), "'η ± σ'");
}

TEST(GnuplotQuoted, EveryQuoteInsideIsDoubled) {
  std::string text;
  for (int c = 1; c < 256; ++c) text += static_cast<char>(c);
  const std::string q = gnuplot_quoted(text);
  ASSERT_GE(q.size(), 2u);
  EXPECT_EQ(q.front(), '\'');
  EXPECT_EQ(q.back(), '\'');
  const std::string inside = q.substr(1, q.size() - 2);
  // Quotes come in pairs only, and no control character is left.
  for (size_t i = 0; i < inside.size(); ++i) {
    const auto u = static_cast<unsigned char>(inside[i]);
    EXPECT_FALSE(u < 0x20 || u == 0x7f) << "control character " << int(u);
    if (inside[i] == '\'') {
      ASSERT_LT(i + 1, inside.size());
      EXPECT_EQ(inside[i + 1], '\'');
      ++i;
    }
  }
}

// gnuplot's messages quote the script, and so any text of a file that reached it: its log is
// shown escaped when it fails (issue 25, item 11). A stand-in gnuplot, first on PATH, writes ESC
// and BEL to stderr and fails.
TEST(GnuplotFolder, AFailedRunsLogIsShownEscaped) {
  std::string bin = testing::TempDir() + "gnuplot_test_XXXXXX";
  ASSERT_NE(::mkdtemp(bin.data()), nullptr);
  {
    std::ofstream out(bin + "/gnuplot");
    out << "#!/bin/sh\nprintf 'line 3: \\033]0;title\\007 bad\\nline 4: next\\n' >&2\nexit 1\n";
  }
  ASSERT_EQ(::chmod((bin + "/gnuplot").c_str(), 0755), 0);
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin + ":" + path).c_str(), 1);
  std::string message;
  try {
    qrl::internal::GnuplotFolder folder;
    folder.render_png("plot sin(x)\n", bin + "/out.png");
  } catch (const qrl::Error& e) {
    message = e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  std::filesystem::remove_all(bin);
  EXPECT_EQ(message.find_first_of("\x1b\x07"), std::string::npos) << message;
  EXPECT_NE(message.find("gnuplot failed (exit 1): line 3: \\x1b]0;title\\x07 bad\nline 4: next\n"),
            std::string::npos)
      << message;
}

}  // namespace
