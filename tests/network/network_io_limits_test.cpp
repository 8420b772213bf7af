// The reader's limits on untrusted bytes: a control byte or an overlong line is refused at once,
// naming its line, and file text in messages is escaped.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "qrl/error.hpp"
#include "qrl/network_io.hpp"

namespace {

std::string refusal(const std::string& text) {
  std::istringstream in(text);
  try {
    qrl::read_network(in, "f.qrl");
  } catch (const qrl::InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(NetworkIoLimits, ControlByteIsRefusedWithItsLineAndColumn) {
  const std::string m = refusal(std::string("box 5 5 5\npart\0icles 1\n", 24));
  EXPECT_EQ(m, "f.qrl:2: expected text (a qrl-network v1 file), got the byte \\x00 at column 5 (binary data?)");
}

TEST(NetworkIoLimits, LineOfMoreThan4096CharactersIsRefused) {
  EXPECT_NE(refusal("box 5 5 5\n" + std::string(4097, ' ') + "\n").find("f.qrl:2: expected a line of at most 4096 characters"),
            std::string::npos);
  // 4096 characters are a line (here blank, skipped); the file then ends too early.
  EXPECT_NE(refusal("box 5 5 5\n" + std::string(4096, ' ') + "\n").find("f.qrl:2: expected 'particles <count>', got the end of the file"),
            std::string::npos);
  // A last line without '\n' counts the same.
  EXPECT_NE(refusal("box 5 5 5\n#" + std::string(4096, 'x')).find("f.qrl:2: expected a line of at most"),
            std::string::npos);
}

TEST(NetworkIoLimits, QuotedTextIsEscapedAndShortened) {
  const std::string m = refusal("box 5 5 \xc3\xa9" + std::string(100, 'x') + "\n");
  EXPECT_NE(m.find("got '\\xc3\\xa9xxx"), std::string::npos) << m;
  EXPECT_NE(m.find("...'"), std::string::npos) << m;
  EXPECT_LT(m.size(), 200u) << m;
}

}  // namespace
