t3dv_module(topology
  SOURCES graph.cpp prepare.cpp morse.cpp reeb.cpp sim.cpp validate.cpp analysis_file.cpp
          capture_analysis.cpp descriptor.cpp
  DEPS t3dv_core t3dv_mesh t3dv_io Eigen3::Eigen TBB::tbb
       PkgConfig::XXHASH zstd::libzstd_shared)
