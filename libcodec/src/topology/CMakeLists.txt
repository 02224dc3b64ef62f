t3dv_module(topology
  SOURCES graph.cpp prepare.cpp morse.cpp reeb.cpp sim.cpp validate.cpp analysis_file.cpp
          descriptor.cpp
  DEPS t3dv_core t3dv_mesh Eigen3::Eigen PkgConfig::XXHASH zstd::libzstd_shared)
