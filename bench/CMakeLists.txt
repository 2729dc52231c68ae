# Benchmarks (not tests). Each compares p25 with an independent library in the same run; the
# scripts beside them run the programs and write docs/results.md tables.
find_package(assimp QUIET)
if(assimp_FOUND)
  add_executable(reader_bench reader_bench.cc)
  target_link_libraries(reader_bench PRIVATE p25_parsers assimp::assimp)
else()
  message(STATUS "p25: assimp not found; bench/reader_bench skipped (apt-get install libassimp-dev)")
endif()

find_package(draco QUIET)
find_path(MESHOPT_INCLUDE meshoptimizer.h)
find_library(MESHOPT_LIB meshoptimizer)
if(draco_FOUND AND MESHOPT_INCLUDE AND MESHOPT_LIB)
  add_executable(codec_bench codec_bench.cc)
  target_include_directories(codec_bench PRIVATE ${MESHOPT_INCLUDE} ${draco_INCLUDE_DIRS})
  target_link_libraries(codec_bench PRIVATE p25_parsers p25_metrics p25_codec_enc p25_codec
                        ${MESHOPT_LIB} draco::draco)
else()
  message(STATUS "p25: Draco or meshoptimizer not found; bench/codec_bench skipped "
                 "(apt-get install libdraco-dev libmeshoptimizer-dev)")
endif()

# capture/ sources: decode speed of each source kind and RecordFrames' write speed; p25's PCD
# reader against pcl::io::loadPCDFile when PCL's io component is installed.
if(TARGET p25_capture)
  add_executable(capture_sources_bench capture_sources_bench.cc)
  target_link_libraries(capture_sources_bench PRIVATE p25_capture)
  find_package(PCL QUIET COMPONENTS common io)
  if(PCL_IO_FOUND)
    target_compile_definitions(capture_sources_bench PRIVATE P25_BENCH_PCL_IO ${PCL_DEFINITIONS})
    target_include_directories(capture_sources_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(capture_sources_bench PRIVATE ${PCL_LIBRARIES})
  endif()
  # capture/face: ReconstructFace speed per step (frames through capture::OpenSource).
  add_executable(capture_face_bench capture_face_bench.cc)
  target_link_libraries(capture_face_bench PRIVATE p25_capture)
  target_compile_definitions(capture_face_bench PRIVATE P25_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Skeleton extraction speed (capture/skeleton); needs capture/ (PCL, OpenNI2, libpng, libtiff).
if(TARGET p25_capture)
  add_executable(capture_skeleton_bench capture_skeleton_bench.cc)
  target_link_libraries(capture_skeleton_bench PRIVATE p25_capture)
  target_compile_definitions(capture_skeleton_bench PRIVATE P25_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
