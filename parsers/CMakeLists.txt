# parsers/: one library per format folder, plus p25_parsers (scene_io dispatch) over all of them.
# libxml2, tinygltf and OpenMesh stay inside this folder (STYLE.md §1).
find_package(LibXml2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMesh QUIET)

function(p25_parser_folder sub)
  p25_glob_sources(srcs ${CMAKE_CURRENT_SOURCE_DIR}/${sub})
  if(NOT srcs)
    set(srcs ${PROJECT_SOURCE_DIR}/cmake/empty.cc)
  endif()
  p25_library(p25_parsers_${sub} SOURCES ${srcs} DEPS p25_scene ${ARGN})
endfunction()

p25_parser_folder(common LibXml2::LibXml2 ZLIB::ZLIB)
p25_parser_folder(x3d p25_parsers_common)
p25_parser_folder(collada p25_parsers_common)
p25_parser_folder(xmt p25_parsers_common)
p25_parser_folder(gltf p25_parsers_common)
if(OpenMesh_FOUND OR TARGET OpenMeshCore)
  p25_parser_folder(meshio p25_parsers_common OpenMeshCore)
else()
  message(STATUS "p25: OpenMesh not found; meshio uses its own readers only")
  p25_parser_folder(meshio p25_parsers_common)
endif()

p25_library(p25_parsers SOURCES scene_io.cc
  DEPS p25_parsers_x3d p25_parsers_collada p25_parsers_xmt p25_parsers_gltf p25_parsers_meshio)
