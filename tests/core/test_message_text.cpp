// oss/message_text.h: messages stay valid UTF-8 whatever bytes they quote.
#include <gtest/gtest.h>

#include "oss/message_text.h"

namespace oss {
namespace {

TEST(MessageText, WellFormedUtf8IsKept) {
  for (const char* s : {"", "plain", "caf\xc3\xa9", "\xe4\xb8\xad\xe6\x96\x87", "\xf0\x9f\x98\x80", "a\\xe9",
                        "\xef\xbf\xbf", "\xf4\x8f\xbf\xbf"}) {
    EXPECT_TRUE(is_utf8(s)) << s;
    EXPECT_EQ(escape_non_utf8(s), s);
  }
}

TEST(MessageText, OtherBytesAreEscaped) {
  EXPECT_EQ(escape_non_utf8("caf\xe9"), "caf\\xe9");                                                 // Latin-1
  EXPECT_EQ(escape_non_utf8(std::string_view("\xff\xfe{\0", 4)), std::string("\\xff\\xfe{\0", 10));  // UTF-16's mark
  EXPECT_EQ(escape_non_utf8("\xc0\xaf"), "\\xc0\\xaf");                                              // overlong '/'
  EXPECT_EQ(escape_non_utf8("\xe0\x80\xaf"), "\\xe0\\x80\\xaf");           // overlong, 3 bytes
  EXPECT_EQ(escape_non_utf8("\xed\xa0\x80"), "\\xed\\xa0\\x80");           // a surrogate, U+D800
  EXPECT_EQ(escape_non_utf8("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // past U+10FFFF
  EXPECT_EQ(escape_non_utf8("ab\xc3"), "ab\\xc3");                         // cut short at the end
  EXPECT_EQ(escape_non_utf8("\xc3(\xc3\xa9"), "\\xc3(\xc3\xa9");           // only the broken one
  for (const char* s : {"caf\xe9", "\xc0\xaf", "\xed\xa0\x80", "ab\xc3", "\x80"}) {
    EXPECT_FALSE(is_utf8(s)) << s;
    EXPECT_TRUE(is_utf8(escape_non_utf8(s)));
  }
}

TEST(MessageText, ControlsAreEscaped) {
  EXPECT_EQ(escape_controls("a\nb\\c\x7f\t"), "a\\x0ab\\\\c\\x7f\\x09");
  EXPECT_EQ(escape_controls("caf\xc3\xa9"), "caf\xc3\xa9");
}

}  // namespace
}  // namespace oss
