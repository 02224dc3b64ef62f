t3dv_module(mesh SOURCES validate.cpp topology_summary.cpp DEPS t3dv_core Eigen3::Eigen)
