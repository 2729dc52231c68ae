# Bone-based animation: skeleton/motion model, BVH reader/writer, scene conversion, retargeting,
# BBA encoder/decoder. Depends on scene/ and codec/ (entropy coder) only.
p25_glob_sources(BBA_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
p25_library(p25_bba SOURCES ${BBA_SRCS} DEPS p25_scene p25_codec p25_codec_enc)
