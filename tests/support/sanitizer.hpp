#pragma once
// Whether this test binary runs under a sanitizer (GCC defines __SANITIZE_ADDRESS__ for
// AddressSanitizer and __SANITIZE_THREAD__ for ThreadSanitizer). Everything runs about 10×
// slower there, so the longest property tests use fewer random instances and the longest
// runs a shorter flight; their assertions are the same.

namespace quadtrack::test {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kUnderSanitizer = true;
#else
inline constexpr bool kUnderSanitizer = false;
#endif

}  // namespace quadtrack::test
