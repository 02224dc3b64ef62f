// Sequential playback measurements shared by bench_compare, bench_decode and bench_play (the
// child process that measures a player's memory): clocks, peak RSS, per-frame Draco stream
// blobs, and decoding every frame of a .t3dv or of a Draco blob in order on one thread.
// Needs only t3dv::decoder and Draco.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "t3dv/status.h"

namespace t3dv::bench {

/// CPU time of the calling thread, ms (the machine is shared: CPU time is what a dedicated
/// core would take; wall time is reported beside it where it matters).
/// Configures glibc's allocator as a streaming player would: Draco allocates ~10 MB of tables
/// per mesh decode, and with the default dynamic thresholds glibc returns them to the kernel
/// and page-faults them back on the next decode (measured: 16 ms instead of 7 ms per keyframe).
/// Both players of the benchmark (t3dv and Draco) run with the same settings.
void configure_player_allocator();

double thread_cpu_ms();
/// CPU time of the whole process (all threads), ms.
double process_cpu_ms();
/// Monotonic wall clock, ms.
double wall_ms();
/// Peak resident set size of this process (getrusage), MiB.
double peak_rss_mib();
/// Peak resident set size of this process's own address space since its exec (VmHWM), MiB;
/// falls back to peak_rss_mib() without /proc.
double own_peak_rss_mib();

/// Reads a blob written by write_stream_blob (compare_util.h): u32 LE count, then per frame
/// u32 LE size + bytes. Errors: kNotFound, kCorrupt (truncated).
Result<std::vector<std::vector<std::uint8_t>>> read_stream_blob(const std::string& path);

/// Sequential decode of every frame, in order, on one thread.
struct Playback {
  std::uint32_t frames = 0;
  double cpu_ms_total = 0, wall_ms_total = 0;
  std::vector<double> frame_cpu_ms;                         ///< per frame
  std::uint64_t keyframe_switches = 0, keyframe_loads = 0;  ///< t3dv only
  double peak_rss_mib = 0;  ///< of the process that played (the child when run_playback_child)
};

/// Plays a .t3dv (Decoder with the default cache; `normals` as Decoder::decode).
Result<Playback> play_t3dv(const std::string& path, bool normals);
/// Plays a blob of per-frame Draco bitstreams (each decoded to positions, UVs, triangles).
Result<Playback> play_draco(const std::string& blob_path);

/// bench_play's main: `bench_play t3dv|t3dv-normals|draco PATH` plays and prints the Playback
/// as one JSON object on stdout. Exit 0, 1 on failure, 2 on usage.
int play_main(int argc, char** argv);

}  // namespace t3dv::bench
