/* t3dv_c_decode: decodes one frame of a .t3dv file to a binary PLY through the C interface.
 *
 *   t3dv_c_decode IN.t3dv FRAME OUT.ply [--skim L] [--stream BYTES]
 *
 * --stream BYTES reads IN (standard input for "-") through a push stream, BYTES at a time, as a
 * player receiving the file would, and decodes FRAME as soon as it (and its textures) can be
 * decoded, without reading the rest; on an input that ends before that, it exits 1 with the
 * need-more-input message. With --progress it also prints on standard error how many bytes had
 * arrived when FRAME became decodable.
 *
 * FRAME is 0-based on the output timeline: the full one, or skim level L's. The PLY has vertex
 * x y z (and s t when the file has texture coordinates) and face vertex_indices, in the
 * canonical order (spec/t3dv-format.md §7.1), so conformance/run can hash it. Exit status: 0
 * written, 1 the input cannot be decoded (the message on stderr, no OUT left behind), 2 usage
 * or output errors. Plain C99: a template for embedding the decoder.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "t3dv/t3dv.h"

static int usage(void) {
  fprintf(stderr,
          "usage: t3dv_c_decode IN.t3dv FRAME OUT.ply [--skim L] [--stream BYTES [--progress]]\n");
  return 2;
}

/* A decimal number in [0, 2^32). */
static int parse_u32(const char* s, uint32_t* out) {
  char* end = NULL;
  unsigned long long v;
  if (!*s || strspn(s, "0123456789") != strlen(s) || strlen(s) > 10) return 0;
  errno = 0;
  v = strtoull(s, &end, 10);
  if (errno || *end || v > 0xFFFFFFFFull) return 0;
  *out = (uint32_t)v;
  return 1;
}

/* The PLY is little-endian; on a big-endian host the 4-byte fields are swapped in place. */
static void to_little_endian(unsigned char* b, size_t count, size_t stride, size_t offset,
                             size_t words) {
  const uint32_t one = 1;
  size_t i, w;
  if (*(const unsigned char*)&one == 1) return;
  for (i = 0; i < count; ++i) {
    for (w = 0; w < words; ++w) {
      unsigned char* p = b + i * stride + offset + 4 * w;
      unsigned char t = p[0];
      p[0] = p[3];
      p[3] = t;
      t = p[1];
      p[1] = p[2];
      p[2] = t;
    }
  }
}

static int fail(t3dv_decoder* dec, const char* in) {
  if (!dec || t3dv_decoder_error(dec)[0])
    fprintf(stderr, "t3dv_c_decode: %s\n", dec ? t3dv_decoder_error(dec) : in);
  t3dv_decoder_destroy(dec);
  return 1;
}

/* Reads (and so verifies) every texture the decoded frame's submeshes use. */
static t3dv_status check_textures(t3dv_decoder* dec, uint32_t submesh_count) {
  t3dv_submesh subs[64];
  t3dv_submesh* all =
      submesh_count <= 64 ? subs : (t3dv_submesh*)malloc(submesh_count * sizeof *all);
  uint32_t s;
  t3dv_status st = all ? t3dv_copy_submeshes(dec, all, submesh_count) : T3DV_ERROR_OUT_OF_MEMORY;
  for (s = 0; st == T3DV_OK && s < submesh_count; ++s) {
    t3dv_texture tex;
    memset(&tex, 0, sizeof tex);
    tex.struct_size = sizeof tex;
    if (all[s].texture != T3DV_NONE) st = t3dv_get_texture(dec, all[s].texture, &tex);
  }
  if (all != subs) free(all);
  return st;
}

/* The output frame `frame` of skim level `skim` (or of the full timeline) as a file frame. */
static t3dv_status output_frame(t3dv_decoder* dec, int use_skim, uint32_t skim, uint32_t frame,
                                uint32_t* target) {
  const uint32_t* timeline;
  size_t count;
  t3dv_status st;
  *target = frame;
  if (!use_skim) return T3DV_OK;
  st = t3dv_get_skim_timeline(dec, skim, &timeline, &count, NULL, NULL);
  if (st != T3DV_OK) return st;
  if (frame >= count) {
    fprintf(stderr, "t3dv_c_decode: frame %lu outside skim level %lu's %lu frames\n",
            (unsigned long)frame, (unsigned long)skim, (unsigned long)count);
    return T3DV_ERROR_INVALID_ARGUMENT;
  }
  *target = timeline[frame];
  return T3DV_OK;
}

/* Decodes the output frame into `info` and reads its textures. */
static t3dv_status decode_output_frame(t3dv_decoder* dec, int use_skim, uint32_t skim,
                                       uint32_t frame, uint32_t* target, t3dv_frame_info* info) {
  t3dv_status st = output_frame(dec, use_skim, skim, frame, target);
  if (st != T3DV_OK) return st;
  memset(info, 0, sizeof *info);
  info->struct_size = sizeof *info;
  st = t3dv_decode_frame(dec, *target, 0, info);
  /* The frame's textures, read as a player would before uploading them: a damaged texture
   * fails the frame here. */
  return st == T3DV_OK ? check_textures(dec, info->submesh_count) : st;
}

/* Pushes IN `piece` bytes at a time until the output frame decodes (T3DV_OK) or fails. */
static t3dv_status stream_decode(t3dv_decoder* dec, const char* in, size_t piece, int use_skim,
                                 uint32_t skim, uint32_t frame, uint32_t* target,
                                 t3dv_frame_info* info, int progress) {
  FILE* f = strcmp(in, "-") == 0 ? stdin : fopen(in, "rb");
  unsigned char* buf = (unsigned char*)malloc(piece);
  t3dv_status st = T3DV_NEED_MORE_INPUT;
  size_t n = 1;
  if (!f || !buf) {
    if (f && f != stdin) fclose(f);
    free(buf);
    fprintf(stderr, "t3dv_c_decode: %s: %s\n", in, f ? "out of memory" : strerror(errno));
    return T3DV_ERROR_IO;
  }
  st = t3dv_decoder_open_stream(dec);
  while (st == T3DV_OK || st == T3DV_NEED_MORE_INPUT) {
    n = fread(buf, 1, piece, f);
    if (n == 0) {
      /* The input ended: a standard-layout file opens now; an incomplete one fails, and the
       * frame's own need-more-input message says what it still needed. */
      char waiting[512];
      snprintf(waiting, sizeof waiting, "%s", t3dv_decoder_error(dec));
      st = t3dv_decoder_push_end(dec);
      if (st != T3DV_OK) {
        fprintf(stderr, "t3dv_c_decode: %s\nt3dv_c_decode: %s\n", waiting, t3dv_decoder_error(dec));
        st = T3DV_NEED_MORE_INPUT;
        break;
      }
    } else {
      st = t3dv_decoder_push(dec, buf, n);
      if (st != T3DV_OK) break;
    }
    st = decode_output_frame(dec, use_skim, skim, frame, target, info);
    if (st != T3DV_NEED_MORE_INPUT || n == 0) break;
  }
  if (st == T3DV_OK && progress) {
    t3dv_file_info fi;
    memset(&fi, 0, sizeof fi);
    fi.struct_size = sizeof fi;
    t3dv_get_file_info(dec, &fi);
    fprintf(stderr, "t3dv_c_decode: frame %lu decodable after %llu of %llu bytes\n",
            (unsigned long)*target, (unsigned long long)t3dv_stream_bytes(dec),
            (unsigned long long)fi.file_bytes);
  }
  if (f != stdin) fclose(f);
  free(buf);
  return st;
}

int main(int argc, char** argv) {
  const char *in, *out;
  uint32_t frame, skim = 0, target = 0, piece = 0;
  int use_skim = 0, progress = 0, a;
  t3dv_decoder* dec = NULL;
  t3dv_frame_info info;
  size_t vertex_bytes, vertex_stride;
  unsigned char *vertices = NULL, *faces = NULL;
  char* tmp = NULL;
  FILE* f = NULL;
  size_t i;
  int ok;

  if (argc < 4) return usage();
  in = argv[1];
  out = argv[3];
  if (!parse_u32(argv[2], &frame)) return usage();
  for (a = 4; a < argc; ++a) {
    if (strcmp(argv[a], "--skim") == 0 && a + 1 < argc && parse_u32(argv[a + 1], &skim)) {
      use_skim = 1;
      ++a;
    } else if (strcmp(argv[a], "--stream") == 0 && a + 1 < argc && parse_u32(argv[a + 1], &piece) &&
               piece > 0) {
      ++a;
    } else if (strcmp(argv[a], "--progress") == 0) {
      progress = 1;
    } else {
      return usage();
    }
  }
  if (progress && !piece) return usage();

  if (t3dv_decoder_create(NULL, &dec) != T3DV_OK) return fail(NULL, "out of memory");
  if (piece) {
    const t3dv_status st =
        stream_decode(dec, in, piece, use_skim, skim, frame, &target, &info, progress);
    if (st == T3DV_NEED_MORE_INPUT) { /* the messages are printed */
      t3dv_decoder_destroy(dec);
      return 1;
    }
    if (st != T3DV_OK) return fail(dec, in);
  } else {
    if (t3dv_decoder_open_file(dec, in) != T3DV_OK) return fail(dec, in);
    if (decode_output_frame(dec, use_skim, skim, frame, &target, &info) != T3DV_OK)
      return fail(dec, in);
  }

  /* Vertex records x y z [s t], interleaved by the strided copies. */
  vertex_stride = info.has_uvs ? 20 : 12;
  vertex_bytes = (size_t)info.vertex_count * vertex_stride;
  vertices = (unsigned char*)malloc(vertex_bytes ? vertex_bytes : 1);
  /* Face records: a count byte (3) then three uint32 indices. */
  faces = (unsigned char*)malloc(info.triangle_count ? (size_t)info.triangle_count * 13 : 1);
  tmp = (char*)malloc(strlen(out) + 5);
  if (!vertices || !faces || !tmp) {
    fprintf(stderr, "t3dv_c_decode: out of memory\n");
    ok = 0;
    goto done;
  }
  ok = t3dv_copy_attribute(dec, T3DV_ATTRIBUTE_POSITIONS, vertices, vertex_bytes, vertex_stride) ==
           T3DV_OK &&
       (!info.has_uvs || t3dv_copy_attribute(dec, T3DV_ATTRIBUTE_UVS, vertices + 12,
                                             vertex_bytes - 12, vertex_stride) == T3DV_OK) &&
       t3dv_copy_attribute(dec, T3DV_ATTRIBUTE_INDICES, faces + 1,
                           info.triangle_count ? (size_t)info.triangle_count * 13 - 1 : 0,
                           13) == T3DV_OK;
  if (!ok) {
    fprintf(stderr, "t3dv_c_decode: %s\n", t3dv_decoder_error(dec));
    goto done;
  }
  for (i = 0; i < info.triangle_count; ++i) faces[13 * i] = 3;
  to_little_endian(vertices, info.vertex_count, vertex_stride, 0, vertex_stride / 4);
  to_little_endian(faces, info.triangle_count, 13, 1, 3);

  /* Written under a temporary name, renamed when complete: no partial OUT on any failure. */
  sprintf(tmp, "%s.tmp", out);
  f = fopen(tmp, "wb");
  ok = f != NULL;
  if (ok) {
    fprintf(f,
            "ply\nformat binary_little_endian 1.0\ncomment t3dv_c_decode frame %lu\n"
            "element vertex %lu\nproperty float x\nproperty float y\nproperty float z\n",
            (unsigned long)target, (unsigned long)info.vertex_count);
    if (info.has_uvs) fprintf(f, "property float s\nproperty float t\n");
    fprintf(f, "element face %lu\nproperty list uchar uint vertex_indices\nend_header\n",
            (unsigned long)info.triangle_count);
    ok = fwrite(vertices, 1, vertex_bytes, f) == vertex_bytes &&
         fwrite(faces, 13, info.triangle_count, f) == info.triangle_count;
    ok = (fclose(f) == 0) && ok;
  }
  if (ok && rename(tmp, out) != 0) {
    remove(out); /* rename() does not replace an existing file on every platform */
    ok = rename(tmp, out) == 0;
  }
  if (!ok) {
    fprintf(stderr, "t3dv_c_decode: %s: cannot write\n", out);
    remove(tmp);
  }

done:
  free(vertices);
  free(faces);
  free(tmp);
  t3dv_decoder_destroy(dec);
  return ok ? 0 : 2;
}
