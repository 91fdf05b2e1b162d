#include "common/utf8.h"

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(Utf8PrefixTest, KeepsValidTextWhole) {
  EXPECT_EQ(Utf8Prefix("plain ascii"), "plain ascii");
  EXPECT_EQ(Utf8Prefix("südwestlich → 北 🙂"), "südwestlich → 北 🙂");
  EXPECT_EQ(Utf8Prefix(""), "");
}

TEST(Utf8PrefixTest, CutsBeforeACharacterNotInsideIt) {
  // "ü" is 2 bytes, "→" 3, "🙂" 4: a cut inside one drops the whole character.
  EXPECT_EQ(Utf8Prefix("aü", 2), "a");
  EXPECT_EQ(Utf8Prefix("aü", 3), "aü");
  EXPECT_EQ(Utf8Prefix("x→y", 3), "x");
  EXPECT_EQ(Utf8Prefix("x→y", 4), "x→");
  EXPECT_EQ(Utf8Prefix("🙂🙂", 7), "🙂");
  EXPECT_EQ(Utf8Prefix("abc", 0), "");
}

TEST(Utf8AbbrevTest, MarksWhereItCut) {
  EXPECT_EQ(Utf8Abbrev("short"), "short");
  EXPECT_EQ(Utf8Abbrev(std::string(100, 'a')), std::string(60, 'a') + "\u2026");
  EXPECT_EQ(Utf8Abbrev("ab🙂", 3), "ab\u2026") << "never inside a character";
}

TEST(Utf8PrefixTest, ReplacesMalformedBytes) {
  EXPECT_EQ(Utf8Prefix("a\xff"
                       "b"),
            "a?b");
  EXPECT_EQ(Utf8Prefix("\xc3"), "?") << "a lead byte at the end";
  EXPECT_EQ(Utf8Prefix("\xc3(x"), "?(x") << "a lead byte without its continuation";
  EXPECT_EQ(Utf8Prefix("\x80\xbf"), "??") << "stray continuation bytes";
  EXPECT_EQ(Utf8Prefix("\xc0\xaf"), "??") << "an overlong '/'";
  EXPECT_EQ(Utf8Prefix("\xe0\x80\xaf"), "???") << "an overlong 3-byte form";
  EXPECT_EQ(Utf8Prefix("\xed\xa0\x80"), "???") << "a UTF-16 surrogate";
  EXPECT_EQ(Utf8Prefix("\xf4\x90\x80\x80"), "????") << "above U+10FFFF";
  EXPECT_EQ(Utf8Prefix("ok\xf0\x9f\x99\x82"), "ok🙂");
}

TEST(PrintableTest, EscapesControlCharactersSoTheTextStaysOnItsLine) {
  EXPECT_EQ(Printable("plain caf\u00e9"), "plain caf\u00e9");
  EXPECT_EQ(Printable("a\nb\r\tc"), "a\\nb\\r\\tc");
  EXPECT_EQ(Printable(std::string("x\x1b[31my\0z\x7f", 10)), "x\\x1b[31my\\x00z\\x7f");
  EXPECT_EQ(Printable("\xff"), "?");         // not UTF-8
  EXPECT_EQ(Printable("abcdef", 3), "abc");  // cut as Utf8Prefix cuts
}

}  // namespace
}  // namespace helm
