#!/usr/bin/env bash
# The README's main job on the built-in sample capture: synth -> encode -> verify -> decode (a
# frame range) -> skim -> report, printing where each output went and the headline numbers.
# Usage: bash tools/demo.sh [OUT_DIR]   (default: out; the tool: $T3DV or build/release/bin/t3dv)
set -euo pipefail
cd "$(dirname "$0")/.."

T3DV=${T3DV:-build/release/bin/t3dv}
OUT=${1:-out}
if [ ! -x "$T3DV" ]; then
  echo "demo: $T3DV is not built (run: cmake --preset release && cmake --build --preset release)" >&2
  exit 1
fi
mkdir -p "$OUT"
start=$(date +%s)
step() { printf '\n== %s\n' "$*"; }

step "1/6 synth: the 750-frame sample capture -> $OUT/sample/"
"$T3DV" synth -o "$OUT/sample"

step "2/6 encode -> $OUT/sample.t3dv"
"$T3DV" encode "$OUT/sample" -o "$OUT/sample.t3dv" --labels "$OUT/sample/labels.json" \
  --json >"$OUT/encode.json"
python3 - "$OUT/encode.json" <<'EOF'
import json, math, sys
j = json.load(open(sys.argv[1]))
frames = j["frame_count"]
geometry = j["geometry_bytes"]
psnr = [p for p in j.get("frame_psnr_db", []) if p is not None and math.isfinite(p)]
print(f"  {frames} frames, {j['class_count']} classes, {j['keyframe_count']} keyframes")
print(f"  geometry {geometry / 1e6:.2f} MB ({geometry / frames / 1e3:.1f} kB/frame), "
      f"textures {j['texture_bytes'] / 1e3:.0f} kB, whole file {j['file_bytes'] / 1e6:.2f} MB")
if psnr:
    psnr.sort()
    print(f"  PSNR against the source: mean {sum(psnr) / len(psnr):.2f} dB, "
          f"5th percentile {psnr[len(psnr) // 20]:.2f} dB, min {psnr[0]:.2f} dB")
print(f"  encode took {j['seconds']:.0f} s")
EOF

step "3/6 verify: every chunk, checksum, cross-reference and frame"
"$T3DV" verify "$OUT/sample.t3dv"

step "4/6 decode frames 0..49 -> $OUT/decoded/"
rm -rf "$OUT/decoded"
"$T3DV" decode "$OUT/sample.t3dv" --frames 0:50 -o "$OUT/decoded"
echo "  $(ls "$OUT/decoded" | grep -c '^frame_') frames written, textures once"

step "5/6 skim: level 2 (redundant frames interpolated, short cycles cut) -> $OUT/sample-skim2.t3dv"
"$T3DV" skim "$OUT/sample.t3dv" --level 2 -o "$OUT/sample-skim2.t3dv" --json >"$OUT/skim.json"
python3 - "$OUT/skim.json" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"  {j['frames_in']} -> {j['frames_out']} frames (ratio {j['ratio']:.2f}:1), "
      f"{j['bytes_in'] / 1e6:.2f} -> {j['bytes_out'] / 1e6:.2f} MB")
EOF

step "6/6 report -> $OUT/report.html"
"$T3DV" report "$OUT/sample.t3dv" -o "$OUT/report.html" --reference "$OUT/sample"

step "done in $(( $(date +%s) - start )) s"
cat <<EOF
  capture        $OUT/sample/
  encoded file   $OUT/sample.t3dv   (summary: $OUT/encode.json)
  decoded frames $OUT/decoded/
  skimmed file   $OUT/sample-skim2.t3dv
  report         $OUT/report.html
  the dictionary stored in the file: $T3DV describe $OUT/sample.t3dv
EOF
