# capture/: RGB-D sources (OpenNI2 device and .oni, frame folders, PCL .pcd and grabber
# sequences), depth filters, the face mesh (PCL greedy projection triangulation) and 16-joint
# skeleton extraction. PCL, OpenNI2, libpng and libtiff stay inside this folder (STYLE.md §1).
# Every dependency is looked up first; when one is missing capture/ (and p25capture and its tests)
# is skipped with a message naming it, and the rest of p25 builds as usual.
find_package(PCL 1.10 QUIET COMPONENTS common kdtree search features surface filters segmentation)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(P25_OPENNI2 QUIET IMPORTED_TARGET libopenni2)
endif()
find_package(PNG QUIET)
find_package(TIFF QUIET)

set(missing "")
if(NOT PCL_FOUND)
  list(APPEND missing "PCL (libpcl-dev)")
endif()
if(NOT P25_OPENNI2_FOUND)
  list(APPEND missing "OpenNI2 (libopenni2-dev)")
endif()
if(NOT PNG_FOUND)
  list(APPEND missing "libpng (libpng-dev)")
endif()
if(NOT TIFF_FOUND)
  list(APPEND missing "libtiff (libtiff-dev)")
endif()
if(missing)
  string(REPLACE ";" ", " missing "${missing}")
  message(STATUS "p25: capture/ skipped: missing ${missing} (scripts/setup.sh installs them)")
  return()
endif()
message(STATUS "p25: capture/ enabled (PCL ${PCL_VERSION}, OpenNI2 ${P25_OPENNI2_VERSION})")

p25_glob_sources(CAPTURE_SRCS ${CMAKE_CURRENT_SOURCE_DIR})
p25_library(p25_capture
  SOURCES ${CAPTURE_SRCS}
  DEPS p25_bba p25_scene p25_base
  PRIVATE_DEPS ${PCL_LIBRARIES} PkgConfig::P25_OPENNI2 PNG::PNG TIFF::TIFF)
# PCL's and Eigen's headers are not -Wall -Wextra clean: include them as system headers.
target_include_directories(p25_capture SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(p25_capture PRIVATE ${PCL_DEFINITIONS})
# Eigen decides whether malloc is 16-byte aligned at compile time and says "no" under
# -fsanitize=address (__SANITIZE_ADDRESS__), while Debian's PCL was built saying "yes": Eigen
# containers that PCL's library fills and our code frees (GreedyProjectionTriangulation's
# members) then go through two different allocators. Keep PCL's answer (glibc x86-64 malloc,
# and ASan's, align to 16).
if(P25_SANITIZE MATCHES "address")
  target_compile_definitions(p25_capture PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# Optional: OpenCV's Haar face detector (libopencv-objdetect-dev, libopencv-imgproc-dev; the
# cascades come from opencv-data). Looked up by header and library, since the split Debian -dev
# packages ship no CMake or pkg-config file. Without it the face finder uses depth only.
option(P25_CAPTURE_OPENCV "Use OpenCV's Haar cascade in capture/face when present" ON)
if(P25_CAPTURE_OPENCV)
  find_path(P25_OPENCV_INCLUDE opencv2/objdetect.hpp PATH_SUFFIXES opencv4)
  find_library(P25_OPENCV_CORE opencv_core)
  find_library(P25_OPENCV_IMGPROC opencv_imgproc)
  find_library(P25_OPENCV_OBJDETECT opencv_objdetect)
endif()
if(P25_CAPTURE_OPENCV AND P25_OPENCV_INCLUDE AND P25_OPENCV_CORE AND P25_OPENCV_IMGPROC
   AND P25_OPENCV_OBJDETECT)
  message(STATUS "p25: capture/face uses OpenCV's Haar cascade (${P25_OPENCV_OBJDETECT})")
  target_include_directories(p25_capture SYSTEM PRIVATE ${P25_OPENCV_INCLUDE})
  target_link_libraries(p25_capture PRIVATE ${P25_OPENCV_OBJDETECT} ${P25_OPENCV_IMGPROC}
                        ${P25_OPENCV_CORE})
  target_compile_definitions(p25_capture PRIVATE P25_CAPTURE_HAVE_OPENCV=1)
else()
  message(STATUS "p25: capture/face without OpenCV (libopencv-objdetect-dev): depth head finder only")
endif()
