#pragma once
// Four lanes of doubles in GCC's vector extension, for the renderer's inner loops: SIMD of
// whatever width the target has (two SSE2 registers on baseline x86-64), each lane computed
// by the same IEEE operations as scalar code written the same way, so with the same bits.
// Lanes are passed by reference only: GCC passes 32-byte vectors by value differently with
// and without AVX, and warns of it.

#include <cstdint>
#include <cstring>

namespace quadtrack::sim {

inline constexpr int kLanes = 4;
using DoubleLanes = double __attribute__((vector_size(kLanes * sizeof(double))));
using Int32Lanes = std::int32_t __attribute__((vector_size(kLanes * sizeof(std::int32_t))));

/// Lanes from four consecutive doubles.
inline void loadLanes(const double* values, DoubleLanes* lanes) { std::memcpy(lanes, values, sizeof(DoubleLanes)); }

}  // namespace quadtrack::sim
