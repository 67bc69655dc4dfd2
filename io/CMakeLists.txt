# HDF5 and BVH readers and writers; implements the engine's frame source and sink.
file(GLOB DECLASH_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/robot/*.cpp)  # io/robot: URDF and MJCF readers
if(NOT DECLASH_IO_SOURCES)
  return()
endif()
add_library(declash_io STATIC ${DECLASH_IO_SOURCES})
# libzip opens and validates .npz archives (zip64, header checks) and reads the members io/zip_directory
# cannot place (CRC-checked, inflate through zlib); zlib deflates on write
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(ZLIB REQUIRED)
# libdeflate (libdeflate-dev) inflates gzip HDF5 chunks on the pipeline's workers (io/deflate_chunks):
# 2.1x zlib's inflate on these chunks, and libhdf5 would inflate on one core behind its lock; and .npz
# members in one call each, with their CRC-32 (io/npz_reader)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
target_link_libraries(declash_io PUBLIC declash_engine PRIVATE HDF5::HDF5 PkgConfig::LIBZIP ZLIB::ZLIB PkgConfig::LIBDEFLATE ${CMAKE_DL_LIBS}
                      declash_warnings)
target_compile_definitions(declash_io PRIVATE
  DECLASH_VERSION="${PROJECT_VERSION}" DECLASH_GIT_COMMIT="${DECLASH_GIT_COMMIT}")

# the shapes file (JSON, nlohmann-json3-dev) and SRDF pair tables (XML, libpugixml-dev): header-only and
# one small library, both maintained Debian packages
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)
target_link_libraries(declash_io PRIVATE nlohmann_json::nlohmann_json pugixml::pugixml)
