#include "render/bitmap_font.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace tstsim::render {
namespace {

std::string glyph_bits(char c) {
  std::string bits;
  for (int y = 0; y < kGlyphHeight; ++y)
    for (int x = 0; x < kGlyphWidth; ++x) bits += glyph_pixel(c, x, y) ? '#' : '.';
  return bits;
}

TEST(BitmapFont, EveryPrintableGlyphIsDistinctAndOnlySpaceIsBlank) {
  std::set<std::string> seen;
  for (char c = 33; c < 127; ++c) {
    const std::string bits = glyph_bits(c);
    EXPECT_NE(bits.find('#'), std::string::npos) << "blank glyph for '" << c << "'";
    EXPECT_TRUE(seen.insert(bits).second) << "duplicate glyph for '" << c << "'";
  }
  EXPECT_EQ(glyph_bits(' ').find('#'), std::string::npos);
}

TEST(BitmapFont, UnknownCharactersDrawAsQuestionMarkAndOutOfCellIsBlank) {
  EXPECT_EQ(glyph_bits('\x01'), glyph_bits('?'));
  EXPECT_EQ(glyph_bits('\xe9'), glyph_bits('?'));
  EXPECT_FALSE(glyph_pixel('H', -1, 0));
  EXPECT_FALSE(glyph_pixel('H', kGlyphWidth, 0));
  EXPECT_FALSE(glyph_pixel('H', 0, kGlyphHeight));
  // 'H': both verticals set on every row, crossbar in the middle.
  for (int y = 0; y < kGlyphHeight; ++y) {
    EXPECT_TRUE(glyph_pixel('H', 0, y));
    EXPECT_TRUE(glyph_pixel('H', 4, y));
  }
  EXPECT_TRUE(glyph_pixel('H', 2, 3));
  EXPECT_FALSE(glyph_pixel('H', 2, 0));
}

}  // namespace
}  // namespace tstsim::render
