# module encoder: capture -> .t3dv (t3dv::codec only; players link t3dv::decoder without it).
t3dv_module(encoder
  SOURCES keyframes.cpp keyframe_simplify.cpp frame_coding.cpp keyframe_merge.cpp
          segment_trials.cpp encode_capture.cpp keyframe_derive.cpp
  DEPS t3dv_core t3dv_mesh t3dv_io t3dv_quality t3dv_topology t3dv_analysis t3dv_dictionary
       t3dv_container t3dv_codec t3dv_fitting TBB::tbb meshoptimizer::meshoptimizer)
