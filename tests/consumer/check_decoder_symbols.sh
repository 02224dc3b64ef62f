#!/usr/bin/env bash
# Checks a built decoder library (libt3dv_decoder.a or .so): it holds no encoder, recognizer or
# writer code (no such symbol defined, none of the encoders of Draco or zstd referenced), and a
# shared one exports the C interface (t3dv_*) only. Usage: check_decoder_symbols.sh LIB static|shared
set -euo pipefail
lib=$1
kind=$2
defined=$(nm -C --defined-only "$lib" 2>/dev/null || true)
undefined=$(nm -C -u "$lib" 2>/dev/null || true)
[ -n "$defined" ] || { echo "$lib: no symbols (not a library?)"; exit 1; }
forbidden='t3dv::ContainerWriter|t3dv::temp_files::|t3dv::write_file_atomic|t3dv::(encode_|serialize_dictionary|learn_dictionary|cluster_leader_rule|compute_skims|quantize_transforms|recogni[sz]e|transcode_skim)|t3dv::Encoder'
if grep -qE "$forbidden" <<<"$defined"; then
  echo "$lib defines encoder, recognizer or writer code:"
  grep -E "$forbidden" <<<"$defined" | head -n 20
  exit 1
fi
if grep -qE 'draco::(Expert)?Encoder|ZSTD_compress|OpenImageIO|tbb::|rtcNew' <<<"$undefined"; then
  echo "$lib references encoder or analysis libraries:"
  grep -E 'draco::(Expert)?Encoder|ZSTD_compress|OpenImageIO|tbb::|rtcNew' <<<"$undefined" | head -n 20
  exit 1
fi
if [ "$kind" = shared ]; then
  exports=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVW]$/ {print $3}')
  if grep -qv '^t3dv_' <<<"$exports"; then
    echo "$lib exports more than the C interface:"
    grep -v '^t3dv_' <<<"$exports" | head -n 20
    exit 1
  fi
  echo "$lib: $(wc -l <<<"$exports") exports, all t3dv_*"
fi
echo "$lib: no encoder, recognizer or writer code"
