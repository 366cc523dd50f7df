// Every message shows input as one printable line.
#include "lamina/common/quote.h"

#include <gtest/gtest.h>

#include "lamina/common/error.h"

namespace lamina {
namespace {

TEST(Quote, EscapesControlCharactersAndInvalidUtf8) {
  EXPECT_EQ(quote("L\nb"), "'L\\nb'");
  EXPECT_EQ(quote("a\tb\rc"), "'a\\tb\\rc'");
  EXPECT_EQ(quote("\x1b[31m"), "'\\x1b[31m'");
  EXPECT_EQ(quote(std::string_view("\0x", 2)), "'\\x00x'");
  EXPECT_EQ(quote("\x7f"), "'\\x7f'");
  EXPECT_EQ(quote("\xff\xfe"), "'\\xff\\xfe'");
  EXPECT_EQ(quote("\xc3"), "'\\xc3'");          // a sequence cut short
  EXPECT_EQ(quote("\xc0\xaf"), "'\\xc0\\xaf'");  // overlong '/'
  EXPECT_EQ(quote("\xed\xa0\x80"), "'\\xed\\xa0\\x80'");  // a surrogate
  EXPECT_EQ(quote("\xc2\x9b"), "'\\x9b'");                // C1 CSI
  EXPECT_EQ(quote("a\u2028b\u202e"), "'a\\u2028b\\u202e'");
}

TEST(Quote, KeepsValidUtf8AndCutsOnCharacters) {
  EXPECT_EQ(quote("Größe µm"), "'Größe µm'");
  EXPECT_EQ(quote("abcdef", 3), "'abc...'");
  EXPECT_EQ(quote("ääää", 2), "'ää...'");  // never inside a two-byte character
  EXPECT_EQ(quote("abc", 3), "'abc'");
  EXPECT_EQ(quote(std::string(1000, 'x')).size(), 60u + 5u);
}

TEST(Quote, EscapingIsIdempotent) {
  const std::string once = escape_for_message("x\n\x01\xff\u2029y");
  EXPECT_EQ(escape_for_message(once), once);
}

TEST(Error, MessageIsOneLineWhateverTheSourceHolds) {
  try {
    throw_bad_input("dir\nname.nrrd", "bad \x1b header\r\n");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "dir\\nname.nrrd: bad \\x1b header\\r\\n");
  }
}

}  // namespace
}  // namespace lamina
