// Force-included into every source of the web build (web/wasm/CMakeLists.txt): fills in the
// C++20 library pieces that emscripten 3.1.6's libc++ (LLVM 14) lacks, so that the library's
// sources compile unchanged.
#pragma once

#include <bit>
#include <cstddef>
#include <memory>
#include <type_traits>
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

#if !defined(__cpp_lib_smart_ptr_for_overwrite)
namespace std {
// libc++ 14 has no std::make_unique_for_overwrite (default-initialised, not value-initialised).
template <class T>
requires(!is_array_v<T>) unique_ptr<T> make_unique_for_overwrite() {
  return unique_ptr<T>(new T);
}
template <class T>
requires is_unbounded_array_v<T> unique_ptr<T> make_unique_for_overwrite(size_t n) {
  return unique_ptr<T>(new remove_extent_t<T>[n]);
}
}  // namespace std
#endif
