# The voxel-grid conformance metric (spec/conformance.md): a leaf, mesh in, numbers out.
t3dv_module(quality SOURCES voxel_set.cpp voxelize.cpp nearest.cpp metric.cpp
            DEPS t3dv_core t3dv_mesh nanoflann::nanoflann)
