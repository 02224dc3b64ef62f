// bench_play t3dv|t3dv-normals|draco PATH: sequential playback in a process of its own (linked
// like a player: t3dv::decoder and Draco only), so its peak RSS is the player's. Run by
// bench_compare and bench_decode.
#include "compare_playback.h"

int main(int argc, char** argv) {
  return t3dv::bench::play_main(argc, argv);
}
