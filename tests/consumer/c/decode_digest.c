/* A player-style C99 program built against an installed t3dv (tests/consumer/run_decoder.sh):
 * decodes frame FRAME of IN (on skim level L's timeline with a third argument) through
 * t3dv/t3dv.h and writes the frame's canonical bytes (spec/reconstruction.md §5) to standard
 * output, for the caller to hash against the conformance manifest. Exit 1 on a decode error.
 * Compiled with -std=c99 -pedantic -Werror. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "t3dv/t3dv.h"

static void put_u32(uint32_t v) {
  unsigned char b[4];
  b[0] = (unsigned char)(v & 0xFF);
  b[1] = (unsigned char)((v >> 8) & 0xFF);
  b[2] = (unsigned char)((v >> 16) & 0xFF);
  b[3] = (unsigned char)(v >> 24);
  fwrite(b, 1, 4, stdout);
}

static void put_f32(float f) {
  union {
    float f;
    uint32_t u;
  } c;
  c.f = f;
  put_u32(c.u);
}

int main(int argc, char** argv) {
  t3dv_decoder* dec = NULL;
  t3dv_frame_info info = {0};
  t3dv_frame_view view = {0};
  uint32_t frame, i;
  if (argc != 3 && argc != 4) {
    fprintf(stderr, "usage: decode_digest IN FRAME [SKIM]\n");
    return 2;
  }
  if (t3dv_version() != T3DV_VERSION) {
    fprintf(stderr, "header %s, library %s\n", T3DV_VERSION_STRING, t3dv_version_string());
    return 2;
  }
  frame = (uint32_t)strtoul(argv[2], NULL, 10);
  if (t3dv_decoder_create(NULL, &dec) != T3DV_OK) return 1;
  if (t3dv_decoder_open_file(dec, argv[1]) != T3DV_OK) goto fail;
  if (argc == 4) {
    const uint32_t* timeline;
    size_t count;
    if (t3dv_get_skim_timeline(dec, (uint32_t)strtoul(argv[3], NULL, 10), &timeline, &count, NULL,
                               NULL) != T3DV_OK)
      goto fail;
    if (frame >= count) goto fail;
    frame = timeline[frame];
  }
  info.struct_size = sizeof info;
  view.struct_size = sizeof view;
  if (t3dv_decode_frame(dec, frame, T3DV_DECODE_NORMALS, &info) != T3DV_OK) goto fail;
  if (t3dv_get_frame_view(dec, &view) != T3DV_OK) goto fail;
  put_u32(view.vertex_count);
  put_u32(view.triangle_count);
  put_u32(view.uvs != NULL);
  put_u32(0);
  for (i = 0; i < 3 * view.vertex_count; ++i) put_f32(view.positions[i]);
  if (view.uvs)
    for (i = 0; i < 2 * view.vertex_count; ++i) put_f32(view.uvs[i]);
  for (i = 0; i < 3 * view.triangle_count; ++i) put_u32(view.indices[i]);
  t3dv_decoder_destroy(dec);
  return 0;
fail:
  fprintf(stderr, "decode_digest: %s\n", t3dv_decoder_error(dec));
  t3dv_decoder_destroy(dec);
  return 1;
}
