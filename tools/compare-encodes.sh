#!/usr/bin/env bash
# Proves that the tree's output is byte-identical to BASE_COMMIT's (issue 19: a redesign with
# byte-identical output).
#
# usage: tools/compare-encodes.sh BASE_COMMIT [--frames N]
#
# BASE_COMMIT is checked out as a detached git worktree beside the tree and built (release,
# -DT3DV_BUILD_WEB=OFF, only the `t3dv` target); the tree itself (with any uncommitted changes)
# is built the same way in build/release. Both tools then
#   - write the built-in sample capture (`t3dv synth`), compared file by file;
#   - encode the base's capture at --quality 0, 5 and 9, with --faststart and with
#     --store-level 1 (labels as tools/demo.sh passes them), compared with cmp;
#   - skim the --quality 5 encode to level 2 and decode its first frames, and encode a short
#     capture of repeated actions at store level 1 and skim it to levels 2 and 3 (frames cut);
#   - run the conformance suite (conformance/run over the committed vectors, `t3dv decode` as
#     the decoder): every frame's digest must be the manifest's, for both tools alike.
# Exits 0 when everything is identical, 1 with what differed otherwise, 2 on bad usage.
#
# The sample is shorter than tools/demo.sh's 750 frames (default 120 frames, --frames N to
# change): ten encodes of the full capture take about 25 minutes on two cores, and 120 frames
# already hold several classes, keyframes, residual chains and skims. The base's build, capture
# and encodes are cached under $T3DV_COMPARE_DIR (default /tmp/t3dv-compare), keyed by commit
# and frame count, so that a run on each commit of a branch only rebuilds and re-encodes the
# tree. Every build and encode runs under flock $T3DV_BUILD_LOCK (default /tmp/t3dv-build.lock),
# with at most two jobs, because the machine is shared.
set -euo pipefail

usage() {
  echo "usage: tools/compare-encodes.sh BASE_COMMIT [--frames N]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
base_arg=$1
shift
frames=120
while [ $# -gt 0 ]; do
  case $1 in
    --frames)
      if [ $# -lt 2 ] || ! [[ $2 =~ ^[1-9][0-9]*$ ]]; then usage; fi
      frames=$2
      shift 2
      ;;
    *) usage ;;
  esac
done

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
base=$(git rev-parse --verify --quiet "$base_arg^{commit}") ||
  { echo "compare-encodes: $base_arg is not a commit" >&2; exit 2; }
work=${T3DV_COMPARE_DIR:-/tmp/t3dv-compare}
lock=${T3DV_BUILD_LOCK:-/tmp/t3dv-build.lock}
base_tree=$work/base-${base:0:12}
base_out=$base_tree/out-$frames
mkdir -p "$work"
run_dir=$(mktemp -d "$work/run.XXXXXX")
trap 'rm -rf "$run_dir"' EXIT

differences=0
differ() {
  echo "DIFFERS  $*"
  differences=$((differences + 1))
}
same() { echo "same     $*"; }
log() { echo "== $*"; }

# Builds the tree at $1 (release preset, no web build, the t3dv target only).
build_tool() {
  local tree=$1 what=$2
  log "build $what ($tree/build/release)"
  (cd "$tree" && flock "$lock" bash -c '
      { [ -f build/release/CMakeCache.txt ] || cmake --preset release -DT3DV_BUILD_WEB=OFF; } &&
      cmake --build --preset release -j2 --target t3dv' >"$run_dir/build-$what.log" 2>&1) || {
    tail -30 "$run_dir/build-$what.log" >&2
    echo "compare-encodes: the build of $what failed" >&2
    exit 1
  }
}

if [ ! -d "$base_tree" ]; then
  mkdir -p "$work"
  git worktree add --detach "$base_tree" "$base" >/dev/null
fi
build_tool "$base_tree" "base-${base:0:12}"
build_tool "$root" "tree"
base_tool=$base_tree/build/release/bin/t3dv
tree_tool=$root/build/release/bin/t3dv
dirty=""
git diff --quiet HEAD -- || dirty=" + uncommitted changes"
echo "base  $(git log -1 --format='%h %s' "$base")"
echo "tree  $(git log -1 --format='%h %s' HEAD)$dirty"
echo "sample: $frames frames of the built-in capture"

# The base's outputs are made once per commit and frame count; a directory appears complete or
# not at all (written under a temporary name, then renamed).
encodes=("q0:--quality 0" "q5:--quality 5" "q9:--quality 9" "faststart:--faststart"
         "store1:--store-level 1")
make_outputs() {  # who tool dir capture
  local who=$1 tool=$2 dir=$3 capture=$4 entry name opts
  for entry in "${encodes[@]}"; do
    name=${entry%%:*}
    opts=${entry#*:}
    log "encode $name ($opts) with the $who"
    # shellcheck disable=SC2086  # opts is a list of words
    flock "$lock" "$tool" encode "$capture" -o "$dir/$name.t3dv" --labels "$capture/labels.json" \
      -q -j2 $opts >/dev/null
  done
  log "skim q5 to level 2 and decode frames 0..7 with the $who"
  flock "$lock" "$tool" skim "$dir/q5.t3dv" --level 2 -o "$dir/q5-skim2.t3dv" -q >/dev/null
  flock "$lock" "$tool" decode "$dir/q5.t3dv" --frames 0:8 --format ply --normals \
    -o "$dir/q5-decoded" -q >/dev/null
}

# The sample's skims keep every frame (its first seconds hold no redundant or repeated part), so
# the transcoder's cuts are checked on a short capture of repeated actions, encoded at store
# level 1 without the tail guard (as conformance/generate's "cycles" vector), skimmed to levels
# 2 and 3.
make_skims() {  # who tool dir
  local who=$1 tool=$2 dir=$3
  log "synth, encode and skim a capture of repeated actions with the $who"
  printf 'stand 1.0\nwave 1.0\nstand 1.0\nwave 1.0\nstand 1.0\n' >"$dir/cycles.txt"
  flock "$lock" "$tool" synth -o "$dir/cycles" --frames 125 --triangles 2000 --seed 1 \
    --script "$dir/cycles.txt" -q -j2 >/dev/null
  flock "$lock" "$tool" encode "$dir/cycles" -o "$dir/cycles.t3dv" --store-level 1 \
    --tail-rounds 0 -q -j2 >/dev/null
  for level in 2 3; do
    flock "$lock" "$tool" skim "$dir/cycles.t3dv" --level $level -o "$dir/cycles-skim$level.t3dv" \
      -q >/dev/null
  done
  rm -rf "$dir/cycles"
}

if [ ! -d "$base_out" ]; then
  staging=$base_out.partial.$$
  rm -rf "$staging"
  mkdir -p "$staging"
  log "synth with the base"
  flock "$lock" "$base_tool" synth -o "$staging/sample" --frames "$frames" -q -j2 >/dev/null
  make_outputs base "$base_tool" "$staging" "$staging/sample"
  mv "$staging" "$base_out"
fi
capture=$base_out/sample
if [ ! -f "$base_out/cycles-skim3.t3dv" ]; then
  make_skims base "$base_tool" "$base_out"
fi

log "synth with the tree"
flock "$lock" "$tree_tool" synth -o "$run_dir/sample" --frames "$frames" -q -j2 >/dev/null
if diff -r -q "$capture" "$run_dir/sample" >"$run_dir/synth.diff"; then
  same "synth: $(find "$capture" -type f | wc -l) files"
else
  differ "synth: $(wc -l <"$run_dir/synth.diff") files"
  head -5 "$run_dir/synth.diff"
fi
rm -rf "$run_dir/sample"

make_outputs tree "$tree_tool" "$run_dir" "$capture"
make_skims tree "$tree_tool" "$run_dir"
for f in q0 q5 q9 faststart store1 q5-skim2 cycles cycles-skim2 cycles-skim3; do
  if out=$(cmp "$base_out/$f.t3dv" "$run_dir/$f.t3dv" 2>&1); then
    same "$f.t3dv: $(stat -c %s "$run_dir/$f.t3dv") bytes"
  else
    differ "$f.t3dv: $out (base $(stat -c %s "$base_out/$f.t3dv") bytes," \
      "tree $(stat -c %s "$run_dir/$f.t3dv") bytes)"
  fi
done
if diff -r -q "$base_out/q5-decoded" "$run_dir/q5-decoded" >"$run_dir/decode.diff"; then
  same "decode q5.t3dv frames 0..7: $(find "$run_dir/q5-decoded" -type f | wc -l) files"
else
  differ "decode q5.t3dv frames 0..7:"
  head -5 "$run_dir/decode.diff"
fi

# Conformance: both tools against the committed vectors. The runner checks every frame's
# digest against the manifest, so two passing runs decode alike; the per-frame verdicts (times
# removed) are compared too, in case the vectors themselves changed between the commits.
if ! git diff --quiet "$base" -- conformance/vectors; then
  differ "conformance/vectors changed since ${base:0:12}"
fi
run_conformance() {  # who tool result-prefix
  log "conformance/run with the $1's t3dv decode"
  set +e
  flock "$lock" /usr/bin/python3 conformance/run --jobs 2 --decoder \
    "$2 decode {in} --frames {frame} -o {out} -q -j1 --normals [--skim {skim}]" >"$3.txt" 2>&1
  echo $? >"$3.rc"
  set -e
}
# The base's run is cached with its outputs (its decoder and the vectors do not change).
if [ ! -f "$base_out/conformance.rc" ]; then
  run_conformance base "$base_tool" "$run_dir/conformance-base"
  cp "$run_dir/conformance-base.txt" "$base_out/conformance.txt"
  cp "$run_dir/conformance-base.rc" "$base_out/conformance.rc"
else
  cp "$base_out/conformance.txt" "$run_dir/conformance-base.txt"
  cp "$base_out/conformance.rc" "$run_dir/conformance-base.rc"
fi
run_conformance tree "$tree_tool" "$run_dir/conformance-tree"
for who in base tree; do
  sed -E 's/ +[0-9]+\.[0-9]+s  / /' "$run_dir/conformance-$who.txt" >"$run_dir/conformance-$who.cmp"
done
for who in base tree; do
  summary=$(tail -1 "$run_dir/conformance-$who.txt")
  if [ "$(cat "$run_dir/conformance-$who.rc")" = 0 ]; then
    same "conformance digests, $who: $summary"
  else
    differ "conformance digests, $who: $summary"
    grep '^FAIL' "$run_dir/conformance-$who.txt" | head -10
  fi
done
if ! diff -q "$run_dir/conformance-base.cmp" "$run_dir/conformance-tree.cmp" >/dev/null; then
  differ "conformance verdicts of base and tree:"
  diff "$run_dir/conformance-base.cmp" "$run_dir/conformance-tree.cmp" | head -10
fi

if [ "$differences" -eq 0 ]; then
  echo "compare-encodes: identical to ${base:0:12}"
  exit 0
fi
echo "compare-encodes: $differences difference(s) from ${base:0:12}"
exit 1
