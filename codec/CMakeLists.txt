# SC3DMC. Encoder objects (*_encoder.cc) live in p25_codec_enc so that a decoder-only build
# (link p25_codec alone) carries no encoder code.
p25_glob_sources(CODEC_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
set(CODEC_ENC_SRCS ${CODEC_SRCS})
list(FILTER CODEC_ENC_SRCS INCLUDE REGEX "_encoder\\.cc$")
list(FILTER CODEC_SRCS EXCLUDE REGEX "_encoder\\.cc$")
if(NOT CODEC_SRCS)
  set(CODEC_SRCS ${PROJECT_SOURCE_DIR}/cmake/empty.cc)
endif()
if(NOT CODEC_ENC_SRCS)
  set(CODEC_ENC_SRCS ${PROJECT_SOURCE_DIR}/cmake/empty.cc)
endif()
p25_library(p25_codec SOURCES ${CODEC_SRCS} DEPS p25_base)
p25_library(p25_codec_enc SOURCES ${CODEC_ENC_SRCS} DEPS p25_codec)
# The decoder rebuilds the connectivity and decodes the positions on two threads (sc3dmc_decoder.h).
find_package(Threads REQUIRED)
target_link_libraries(p25_codec PUBLIC Threads::Threads)
