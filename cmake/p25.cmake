# Helpers shared by every module's CMakeLists.txt.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
# No fused multiply-add contraction: decoders compute predictions and dequantized values in
# floating point, and every platform must get the same bits (conformance MD5s; x86-64 without
# -march has no FMA, so this changes nothing there).
add_compile_options(-ffp-contract=off)
# One section per function and datum, so that a binary linked with --gc-sections keeps only what
# is reachable from main (p25play uses this to show that no XML writer is reachable from the MP4
# path, docs/player.md).
add_compile_options(-ffunction-sections -fdata-sections)

if(P25_SANITIZE)
  message(STATUS "p25: building with -fsanitize=${P25_SANITIZE}")
  add_compile_options(-fsanitize=${P25_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${P25_SANITIZE})
endif()

if(P25_BUILD_FUZZERS)
  # Coverage instrumentation for every library; the fuzz targets add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# p25_library(NAME SOURCES... [DEPS libs...]): a static library with includes rooted at the repo.
function(p25_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  if(ARG_DEPS)
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  endif()
  if(ARG_PRIVATE_DEPS)
    target_link_libraries(${name} PRIVATE ${ARG_PRIVATE_DEPS})
  endif()
endfunction()

# Sources of one folder (recursive), without tests.
function(p25_glob_sources out dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cc)
  list(FILTER srcs EXCLUDE REGEX "_test\\.cc$")
  set(${out} ${srcs} PARENT_SCOPE)
endfunction()
