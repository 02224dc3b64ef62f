# module capi: the C interface (t3dv/t3dv.h) over the Decoder. Part of the decoder library.
t3dv_module(capi SOURCES t3dv_c.cpp DEPS t3dv_core t3dv_container t3dv_codec)
