# Every tests/<dir>/**/<name>_test.cc becomes one GoogleTest executable registered with ctest.
# Link rule: a test under tests/unit/<module>/ whose file name starts with "<sub>_" links
# p25_<module>_<sub> when that target exists, else p25_<module>; tests elsewhere (roundtrip/,
# corrupt/, regress/) link every library. All link p25_testing (shared-data lookup).
find_package(GTest REQUIRED)
include(GoogleTest)

find_package(ZLIB REQUIRED)
file(GLOB P25_TESTING_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/testing/*.cc)
p25_library(p25_testing SOURCES ${P25_TESTING_SRCS} DEPS p25_base GTest::gtest ZLIB::ZLIB)
target_compile_definitions(p25_testing PUBLIC P25_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(P25_ALL_LIBS p25_parsers p25_codec_enc p25_codec p25_scene p25_base)
foreach(extra p25_part25 p25_metrics)
  if(TARGET ${extra})
    list(INSERT P25_ALL_LIBS 0 ${extra})
  endif()
endforeach()
foreach(extra p25_mp4 p25_bba p25_tools p25_player p25_tools_play p25_capture p25_tools_capture)
  if(TARGET ${extra})
    list(INSERT P25_ALL_LIBS 0 ${extra})
  endif()
endforeach()

file(GLOB_RECURSE P25_TEST_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${P25_TEST_SRCS})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  set(libs ${P25_ALL_LIBS})
  if(rel MATCHES "^unit/([a-z0-9]+)/")
    set(module ${CMAKE_MATCH_1})
    # Optional modules' tests exist only when the module builds (player/: GL, EGL, GLFW, GLM).
    if(module STREQUAL "player" AND NOT TARGET p25_player)
      continue()
    endif()
    if(module STREQUAL "capture" AND NOT TARGET p25_capture)
      continue()  # capture/: PCL, OpenNI2, libpng or libtiff missing
    endif()
    string(REGEX MATCH "^[a-z0-9]+" sub ${name})
    if(TARGET p25_${module}_${sub})
      set(libs p25_${module}_${sub})
    elseif(TARGET p25_${module})
      set(libs p25_${module})
    endif()
    if(module STREQUAL "codec")
      set(libs p25_codec_enc p25_codec)
    endif()
    if(module STREQUAL "player")
      set(libs p25_player)
      foreach(extra p25_player_core p25_bba p25_tools_play p25_tools)
        if(TARGET ${extra})
          list(INSERT libs 0 ${extra})
        endif()
      endforeach()
    endif()
  endif()
  # capture/ and p25capture tests outside unit/capture exist only when capture/ builds.
  if(name MATCHES "^(p25capture|capture_)" AND NOT TARGET p25_tools_capture)
    continue()
  endif()
  if(name STREQUAL "no_xml_writer_test" AND NOT TARGET p25play)
    continue()  # P25_BUILD_TOOLS=OFF: nothing to inspect
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs} p25_testing GTest::gtest_main)
  if(name STREQUAL "no_xml_writer_test")
    # The binary and archives whose symbols the test compares (docs/player.md).
    add_dependencies(${name} p25play)
    target_compile_definitions(${name} PRIVATE
      P25PLAY_BINARY="$<TARGET_FILE:p25play>"
      P25_PARSERS_LIB="$<TARGET_FILE:p25_parsers>"
      P25_PARSERS_X3D_LIB="$<TARGET_FILE:p25_parsers_x3d>"
      P25_PARSERS_COLLADA_LIB="$<TARGET_FILE:p25_parsers_collada>"
      P25_PARSERS_XMT_LIB="$<TARGET_FILE:p25_parsers_xmt>"
      P25_PARSERS_GLTF_LIB="$<TARGET_FILE:p25_parsers_gltf>"
      P25_PART25_LIB="$<TARGET_FILE:p25_part25>")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "P25_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
