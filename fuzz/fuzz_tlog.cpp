// mavlink::readTlog on a .tlog, through a scratch file; each record's frame then goes
// through a FrameParser and is decoded as every message quadtrack knows. Documented error:
// common::InputError (readTlog); the parser and decoder throw nothing.
#include <cstddef>
#include <cstdint>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "mavlink/frame.hpp"
#include "mavlink/tlog.hpp"
#include "mavlink_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mav = quadtrack::mavlink;
  const auto path = quadtrack::fuzz::writeScratchFile("fuzz.tlog", quadtrack::fuzz::asText(data, size));
  static const mav::MessageCatalog catalog;
  try {
    mav::FrameParser parser(catalog);
    for (const mav::TlogRecord& record : mav::readTlog(path.string())) {
      for (const mav::Frame& frame : parser.feed(record.frame)) (void)quadtrack::fuzz::decodeFrame(frame, catalog);
    }
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
