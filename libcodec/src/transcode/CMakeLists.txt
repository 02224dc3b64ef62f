# module transcode: skim transcoding (`t3dv skim`, spec/dictionary.md §14): rewrites a
# store-level-1 file into one skim's frames with the decoder's records, using no encoder stage
# (t3dv::codec only).
t3dv_module(transcode
  SOURCES skim_transcode.cpp
  DEPS t3dv_core t3dv_container t3dv_dictionary t3dv_codec)
