#include "plot/svg_file.hpp"

#include "common/file_io.hpp"

namespace quadtrack::plot {

void writeSvgFile(const std::string& path, const std::string& svg) { common::writeFileAtomic(path, svg); }

}  // namespace quadtrack::plot
