p25_glob_sources(SCENE_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
p25_library(p25_scene SOURCES ${SCENE_SRCS} DEPS p25_base)
