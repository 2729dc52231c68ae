# Benchmarks (not tests). Each compares p25 with an independent library in the same run; the
# scripts beside them run the programs and write docs/results.md tables.
find_package(assimp QUIET)
if(assimp_FOUND)
  add_executable(reader_bench reader_bench.cc)
  target_link_libraries(reader_bench PRIVATE p25_parsers assimp::assimp)
else()
  message(STATUS "p25: assimp not found; bench/reader_bench skipped (apt-get install libassimp-dev)")
endif()
