// A 5 x 7 pixel bitmap font for the captions of rendered pictures (printable ASCII; any
// other character is drawn as '?'). Private to render.cpp.
#pragma once

#include <array>
#include <cstdint>

namespace fragkit::sim::detail {

constexpr int kGlyphWidth = 5;    ///< [font pixels]
constexpr int kGlyphHeight = 7;   ///< [font pixels]
constexpr int kGlyphAdvance = 6;  ///< glyph width plus one column of space [font pixels]

/// The glyph of `c`: 7 rows top to bottom, bit 4 the leftmost of the 5 columns.
const std::array<std::uint8_t, kGlyphHeight>& glyph(char c);

}  // namespace fragkit::sim::detail
