#pragma once
// Figures on disk: an SVG file is written whole or not at all, so a run that fails while
// writing its figures never leaves a truncated one that a viewer shows half drawn.

#include <string>

namespace quadtrack::plot {

/// Writes the SVG text to path atomically (common::writeFileAtomic): the file is either
/// complete or absent. Throws common::InputError on failure.
void writeSvgFile(const std::string& path, const std::string& svg);

}  // namespace quadtrack::plot
