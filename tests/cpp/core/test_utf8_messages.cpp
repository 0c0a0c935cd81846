// Messages are valid UTF-8: well-formed sequences pass through, every other byte is \xNN.
#include <gtest/gtest.h>

#include "freeswing/core/error.hpp"
#include "freeswing/core/json_writer.hpp"

using namespace freeswing;

TEST(Utf8Messages, EscapesOnlyInvalidBytes) {
  EXPECT_EQ(escape_invalid_utf8("plain ascii"), "plain ascii");
  EXPECT_EQ(escape_invalid_utf8("J2 \xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"), "J2 \xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80");
  EXPECT_EQ(escape_invalid_utf8("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(escape_invalid_utf8("a\xc3"), "a\\xc3");                  // truncated sequence
  EXPECT_EQ(escape_invalid_utf8("\xc3\x28"), "\\xc3(");               // bad continuation
  EXPECT_EQ(escape_invalid_utf8("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(escape_invalid_utf8("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate
  EXPECT_EQ(escape_invalid_utf8("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // above U+10FFFF
  EXPECT_EQ(escape_invalid_utf8(std::string("a\0b", 3)), std::string("a\0b", 3));
}

TEST(Utf8Messages, InputErrorAndJsonAreEscaped) {
  EXPECT_STREQ(InputError("field '\xff': unknown").what(), "field '\\xff': unknown");
  JsonWriter j;
  j.begin_object().field("message", std::string("k\xfe\n")).end_object();
  EXPECT_EQ(j.str(), "{\"message\":\"k\\\\xfe\\n\"}");
}
