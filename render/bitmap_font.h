#pragma once
// A 5 x 7 pixel bitmap font for printable ASCII (32..126), drawn by the renderer itself so the
// HUD needs no font files. Designed for this project.

namespace tstsim::render {

inline constexpr int kGlyphWidth = 5;   ///< Glyph pixels per row.
inline constexpr int kGlyphHeight = 7;  ///< Glyph rows.
inline constexpr int kCellWidth = 6;    ///< Advance per character (pixels at scale 1).
inline constexpr int kCellHeight = 9;   ///< Line height (pixels at scale 1).

/// Whether pixel (x, y) of character c is set; y = 0 is the top row. Characters outside 32..126
/// render as '?'.
[[nodiscard]] bool glyph_pixel(char c, int x, int y);

}  // namespace tstsim::render
