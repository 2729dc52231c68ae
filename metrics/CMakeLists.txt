# metrics/: geometric comparison of meshes (Metro-style surface distances) for p25diff, the
# benchmarks and the tests.
p25_glob_sources(METRICS_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
p25_library(p25_metrics SOURCES ${METRICS_SRCS} DEPS p25_scene)
