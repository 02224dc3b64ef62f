// Which SIMD paths the voxelizer takes. Both give the same voxels (the same IEEE operations in
// the same order); the wider one is faster where the CPU has it.
#pragma once

namespace t3dv::quality_detail {

/// True when voxelize() uses its AVX2 paths: the CPU (and OS) support AVX2 and
/// set_baseline_simd(true) is not in force.
bool uses_avx2();

/// Forces the SSE2 baseline paths on (true) or lets the CPU decide (false), for tests that
/// check both paths give the same voxels. Takes effect for voxelize() calls that start later.
void set_baseline_simd(bool baseline_only);

}  // namespace t3dv::quality_detail
