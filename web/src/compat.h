// Force-included into every source of the web build (web/wasm/CMakeLists.txt): fills in the
// C++20 library pieces that emscripten 3.1.6's libc++ (LLVM 14) lacks, so that the library's
// sources compile unchanged.
#pragma once

#include <bit>
#include <version>

#if !defined(__cpp_lib_bit_cast)
namespace std {
// libc++ 14 has no std::bit_cast; clang 14 has the builtin it wraps.
template <class To, class From>
constexpr To bit_cast(const From& from) noexcept {
  static_assert(sizeof(To) == sizeof(From), "bit_cast: sizes differ");
  return __builtin_bit_cast(To, from);
}
}  // namespace std
#endif
