// Fuzzes the dict prefix parser (the part of the dictionary chunk the container reads for
// `info`); the dictionary module's own payload parser gets its target with that module.
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  fuzz::for_each_payload({data, size}, format::kChunkDictionary,
                         [&](std::span<const std::uint8_t> p, const ContainerReader*) {
                           auto d = parse_dictionary_summary(p);
                           if (d.ok() && p.size() < format::kDictionaryPrefixBytes)
                             __builtin_trap();
                         });
  return 0;
}
