# The decoder's per-frame fast paths (padded layout, skin plan, normal plan) against the
# reference arithmetic of spec/reconstruction.md, bit for bit.
t3dv_add_test(test_decode_fast
  SOURCES test_decode_fast.cpp
  MODULES core mesh container dictionary codec)
