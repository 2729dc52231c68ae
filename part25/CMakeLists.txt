# part25/: the MPEG-4 Part 25 system layer: scene <-> codec array adaptation, the binding of the
# scene description to its elementary streams, and the MP4 encode/decode of whole scenes.
p25_glob_sources(PART25_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
p25_library(p25_part25 SOURCES ${PART25_SRCS}
  DEPS p25_parsers p25_bba p25_mp4 p25_codec_enc p25_codec p25_scene ZLIB::ZLIB)
