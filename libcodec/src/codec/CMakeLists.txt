# The reconstruction half of the codec (what the decoder needs): keyframe bitstreams, node
# transforms, skinning. The encoder half joins it with the codec issue.
t3dv_module(codec SOURCES keyframe_codec.cpp rigid_transform.cpp skinning.cpp
            DEPS t3dv_core t3dv_mesh draco::draco)
