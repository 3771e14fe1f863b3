#pragma once
// The harnesses that fuzz_replay (make test's ASan tree) holds: each harness's libFuzzer entry
// points, renamed when it is compiled into fuzz_replay (fuzz/CMakeLists.txt writes the table).

#include <cstddef>
#include <cstdint>
#include <span>

namespace quadtrack::fuzz {

/// One harness: its name (fuzz_NAME.cpp), LLVMFuzzerTestOneInput and, when the harness
/// defines one, LLVMFuzzerInitialize (else nullptr).
struct ReplayHarness {
  const char* name;
  int (*test_one_input)(const std::uint8_t* data, std::size_t size);
  int (*initialize)(int* argc, char*** argv);
};

/// Every harness compiled into fuzz_replay, in the order fuzz/CMakeLists.txt adds them.
std::span<const ReplayHarness> replayHarnesses();

}  // namespace quadtrack::fuzz
