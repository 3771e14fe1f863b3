# MCAP (mcap.dev/spec): our writer and reader of the container Foxglove and Lichtblick open,
# with zstd chunks (libzstd) and zlib's CRC-32. Only common: any module may record to it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(QUADTRACK_ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
quadtrack_add_library(mcap
  SOURCES mcap_format.cpp mcap_writer.cpp mcap_reader.cpp
  DEPS quadtrack::common)
target_link_libraries(quadtrack_mcap PRIVATE PkgConfig::QUADTRACK_ZSTD ZLIB::ZLIB)
