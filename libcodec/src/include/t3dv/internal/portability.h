// Compiler- and CPU-specific features of the decode path, behind macros with portable
// fallbacks, so that the decoder builds with any C++20 compiler (g++ and clang++ are tested).
//
// T3DV_SSE2: 1 when the SSE2 paths of skinning and normals are compiled (x86-64, unless the
// build defines T3DV_NO_SIMD, i.e. -DT3DV_SIMD=OFF); 0 selects their scalar paths, which give
// bit-identical results (spec/reconstruction.md fixes the order of every float operation; the
// ctest install.decoder_portable checks it on the conformance vectors).
#pragma once

#if defined(__SSE2__) && !defined(T3DV_NO_SIMD)
#define T3DV_SSE2 1
#else
#define T3DV_SSE2 0
#endif

// T3DV_ADD_OVERFLOW(a, b, r) / T3DV_MUL_OVERFLOW(a, b, r): *r = a op b for unsigned 64-bit
// values; true when the result wrapped.
#if defined(__GNUC__) || defined(__clang__)
#define T3DV_ADD_OVERFLOW(a, b, r) __builtin_add_overflow(a, b, r)
#define T3DV_MUL_OVERFLOW(a, b, r) __builtin_mul_overflow(a, b, r)
#else
#include <cstdint>
namespace t3dv::portable {
inline bool add_overflow(std::uint64_t a, std::uint64_t b, std::uint64_t* r) {
  *r = a + b;
  return *r < a;
}
inline bool mul_overflow(std::uint64_t a, std::uint64_t b, std::uint64_t* r) {
  *r = a * b;
  return a != 0 && *r / a != b;
}
}  // namespace t3dv::portable
#define T3DV_ADD_OVERFLOW(a, b, r) ::t3dv::portable::add_overflow(a, b, r)
#define T3DV_MUL_OVERFLOW(a, b, r) ::t3dv::portable::mul_overflow(a, b, r)
#endif
