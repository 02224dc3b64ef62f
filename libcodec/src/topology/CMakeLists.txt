t3dv_module(topology
  SOURCES graph.cpp prepare.cpp morse.cpp reeb.cpp sim.cpp validate.cpp
  DEPS t3dv_core t3dv_mesh meshoptimizer::meshoptimizer Eigen3::Eigen)
