// Links only t3dv::decoder: the decode-only library must stand alone.
#include <t3dv/mesh.h>
#include <t3dv/status.h>
#include <t3dv/t3dv.h>

#include <cstdio>

int main() {
  t3dv::Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  const auto report = t3dv::validate_mesh(mesh, "consumer");
  if (!report.ok()) return 1;
  std::printf("decoder consumer: %zu triangles, %zu components\n", mesh.triangle_count(),
              t3dv::analyse_topology(mesh).components.size());
  // The static decoder library carries the C interface too.
  if (t3dv_version() != T3DV_VERSION) return 1;
  std::printf("decoder consumer: C interface %s\n", t3dv_version_string());
  return 0;
}
