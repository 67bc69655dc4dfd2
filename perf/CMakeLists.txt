# Benchmarks, never pass/fail tests (DESIGN §5). Each program prints frames/s; perf/throughput.sh runs
# them all with the CLI and prints the table of perf/RESULTS.md.

# kernels, scalar reference vs batched, with the ratio table printed by bench_main.cpp
add_executable(declash_bench_kernels bench_kernels.cpp bench_main.cpp)
target_link_libraries(declash_bench_kernels PRIVATE declash_engine declash_datasets benchmark::benchmark
                      declash_warnings)

# the C++ reference for declash.check on in-memory arrays: BatchEngine::check over a whole file's frames
# held in memory, with the CLI's collision model (perf/python_check_rate.py runs it beside the Python call)
add_executable(declash_array_check_rate array_check_rate.cpp)
target_link_libraries(declash_array_check_rate PRIVATE declash_cli declash_warnings)

# the bound set by reading /frames/local_rotation alone, with no computation
add_executable(declash_read_bound read_bound.cpp)
target_link_libraries(declash_read_bound PRIVATE HDF5::HDF5 declash_warnings)

# the bound set by inflating a gzip file's chunks on one core: zlib (libhdf5's) vs libdeflate (io/deflate_chunks)
find_package(PkgConfig REQUIRED)
pkg_check_modules(DECLASH_PERF_LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(ZLIB REQUIRED)
add_executable(declash_inflate_bound inflate_bound.cpp)
target_link_libraries(declash_inflate_bound PRIVATE declash_io HDF5::HDF5 PkgConfig::DECLASH_PERF_LIBDEFLATE ZLIB::ZLIB
                      declash_warnings)

# what the preflight child of io/hdf5_preflight.hpp costs on a file, beside the in-process open
add_executable(declash_preflight_cost preflight_cost.cpp)
target_link_libraries(declash_preflight_cost PRIVATE declash_io declash_warnings)

# peers in the same run: MuJoCo's collision pipeline and FCL's capsule distance, only where Debian's
# libmujoco-dev and libfcl-dev are installed; skipped cleanly otherwise
# Debian 12's mujocoConfig.cmake names a qhull include directory that the package does not ship, so
# both libraries are found by file rather than by their CMake packages.
find_library(DECLASH_MUJOCO_LIBRARY NAMES mujoco)
find_path(DECLASH_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(DECLASH_FCL_LIBRARY NAMES fcl)
find_path(DECLASH_FCL_INCLUDE_DIR fcl/narrowphase/distance.h)
find_library(DECLASH_CCD_LIBRARY NAMES ccd)
if(DECLASH_MUJOCO_LIBRARY AND DECLASH_MUJOCO_INCLUDE_DIR AND DECLASH_FCL_LIBRARY AND DECLASH_FCL_INCLUDE_DIR
   AND DECLASH_CCD_LIBRARY AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_peers.cpp)
  message(STATUS "perf: MuJoCo and FCL found, building declash_bench_peers")
  add_executable(declash_bench_peers bench_peers.cpp bench_main.cpp)
  # their headers are not ours: SYSTEM keeps their warnings out of -Werror
  target_include_directories(declash_bench_peers SYSTEM PRIVATE ${DECLASH_MUJOCO_INCLUDE_DIR} ${DECLASH_FCL_INCLUDE_DIR})
  target_link_libraries(declash_bench_peers PRIVATE declash_engine declash_datasets ${DECLASH_MUJOCO_LIBRARY}
                        ${DECLASH_FCL_LIBRARY} ${DECLASH_CCD_LIBRARY} benchmark::benchmark declash_warnings)
else()
  message(STATUS "perf: MuJoCo or FCL not found (apt-get install libmujoco-dev libfcl-dev), skipping the peer benchmark")
endif()

# MuJoCo's kinematics + collision on a robot description, beside `declash check` of the same description
if(DECLASH_MUJOCO_LIBRARY AND DECLASH_MUJOCO_INCLUDE_DIR)
  add_executable(declash_mujoco_robot_rate mujoco_robot_rate.cpp)
  target_include_directories(declash_mujoco_robot_rate SYSTEM PRIVATE ${DECLASH_MUJOCO_INCLUDE_DIR})
  target_link_libraries(declash_mujoco_robot_rate PRIVATE ${DECLASH_MUJOCO_LIBRARY} declash_warnings)
endif()

# what looking up every chunk's address costs: libhdf5 1.10's per-call index iteration vs one B-tree walk
add_executable(declash_chunk_lookup_cost chunk_lookup_cost.cpp)
target_link_libraries(declash_chunk_lookup_cost PRIVATE declash_io HDF5::HDF5 declash_warnings)
