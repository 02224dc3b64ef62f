# module analysis: the capture-level side of .t3da files (t3dv/internal/analysis_file.h): analyse every
# frame of a capture in parallel, check a stored analysis against the capture's files, read and
# write .t3da files. The per-frame analysis and the file's bytes are topology's
# (t3dv/internal/topology.h, t3dv/internal/analysis_format.h), which reads no file itself.
t3dv_module(analysis
  SOURCES capture_analysis.cpp
  DEPS t3dv_core t3dv_mesh t3dv_io t3dv_topology TBB::tbb)
