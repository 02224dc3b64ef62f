# Encoder-side geometry: closest points, skin bindings, node-transform fits.
if(TARGET t3dv_fitting)
  set(T3DV_FITTING_MODULES core mesh io container dictionary codec topology fitting)
  t3dv_add_test(test_fitting
    SOURCES test_fitting_surface.cpp test_fitting_skin.cpp test_fitting_fit.cpp
    MODULES ${T3DV_FITTING_MODULES}
    LIBS draco::draco zstd::libzstd_shared PkgConfig::XXHASH TBB::tbb)
  # On sample-capture frames (t3dv/internal/synth.h), through the real Draco round trip.
  if(TARGET t3dv_synth)
    t3dv_add_test(test_fitting_sample SOURCES test_fitting_sample.cpp
      MODULES ${T3DV_FITTING_MODULES} synth
      LIBS draco::draco zstd::libzstd_shared PkgConfig::XXHASH TBB::tbb OpenImageIO::OpenImageIO)
  endif()
endif()
