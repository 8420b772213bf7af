// gnuplot_quoted: any text becomes one gnuplot single-quoted string, inside which gnuplot
// substitutes nothing (no `command`, no @macro) and which no character can end early.
#include "app/gnuplot.hpp"

#include <gtest/gtest.h>

#include <string>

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

}  // namespace
