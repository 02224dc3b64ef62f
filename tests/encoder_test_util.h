// Shared by the encoder's end-to-end tests (test_encoder.cpp, test_encoder_properties.cpp): a
// small synth capture written once per test binary, and encode / read helpers.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scratch_dir.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"

namespace t3dv::encoder_test {

namespace fs = std::filesystem;

inline fs::path temp_dir(const std::string& name) {
  return test::scratch_dir("t3dv_encoder_" + name);
}

/// A small capture shared by the tests of this binary (written once).
inline const fs::path& small_capture() {
  static const fs::path dir = [] {
    // Two poses, each held for a while: classes with several frames, as in a real capture.
    const fs::path d = temp_dir("capture");
    std::ofstream(d / "two.script") << "stand 0.5\nraise_arms 0.5\n";
    SynthOptions o;
    o.frames = 24;
    o.triangles = 2500;
    o.seed = 3;
    o.script_path = (d / "two.script").string();
    EXPECT_TRUE(write_synth_capture(o, d.string()).ok());
    return d;
  }();
  return dir;
}

inline Capture open(const fs::path& dir) {
  auto c = open_capture(dir.string());
  EXPECT_TRUE(c.ok()) << c.status().message();
  return *c;
}

inline EncodeSummary encode(const fs::path& capture, const fs::path& out, EncoderOptions o = {}) {
  o.advanced.psnr_samples = 2;
  auto s = encode_capture(open(capture), out.string(), o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : EncodeSummary{};
}

inline std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  auto b = read_file_bytes(p.string());
  EXPECT_TRUE(b.ok());
  return b.ok() ? *b : std::vector<std::uint8_t>{};
}

}  // namespace t3dv::encoder_test
