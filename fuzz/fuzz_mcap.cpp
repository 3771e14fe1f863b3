// mcap::readMcapBytes on MCAP bytes. Documented error: common::InputError. The chunk limit
// is 16 MiB here instead of the default 1 GiB (the option is the user's; a hostile file's
// claimed chunk size is what it bounds, and 1 GiB per input would only slow the search).
#include <cstddef>
#include <cstdint>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "mcap/mcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  quadtrack::mcap::McapReaderOptions options;
  options.max_chunk_uncompressed_bytes = std::uint64_t{16} << 20;
  try {
    (void)quadtrack::mcap::readMcapBytes(quadtrack::fuzz::asText(data, size), "fuzz.mcap", options);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
