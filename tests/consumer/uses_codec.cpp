// Links t3dv::codec: the full library with its I/O dependencies.
#include <t3dv/io.h>

#include <cstdio>

int main() {
  // A missing file must come back as a Status, not an exception or crash.
  const auto mesh = t3dv::read_mesh("/nonexistent/frame_00000.obj");
  if (mesh.ok()) return 1;
  std::printf("codec consumer: %s\n", mesh.status().to_string().c_str());
  return 0;
}
