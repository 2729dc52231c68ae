# p25_mp4: ISO base media file boxes, MPEG-4 object descriptors, the Part 25 muxer and demuxer.
# Knows bytes and descriptors only (STYLE.md §1): depends on p25_base and nothing else.
p25_glob_sources(P25_MP4_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
p25_library(p25_mp4 SOURCES ${P25_MP4_SRCS} DEPS p25_base)
