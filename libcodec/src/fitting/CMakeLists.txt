# Encoder-side geometry of the codec: closest points, skin bindings, node-transform fits.
# Linked into t3dv::codec only (the decoder needs none of it).
t3dv_module(fitting
  SOURCES surface_target.cpp skin_binding.cpp initial_transforms.cpp fit_transforms.cpp
  DEPS t3dv_core t3dv_mesh t3dv_codec t3dv_topology nanoflann::nanoflann embree Eigen3::Eigen)
