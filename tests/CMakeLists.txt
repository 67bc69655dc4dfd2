# One GoogleTest executable per module; each file tests the source file of the same name.
set(DECLASH_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/datasets/real" CACHE PATH
    "Real public motion data; tests that need it skip, with the reason, where it is absent")

function(declash_test_suite name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name}_tests ${sources})
  target_link_libraries(${name}_tests PRIVATE ${ARGN} GTest::gtest_main declash_warnings)
  target_compile_definitions(${name}_tests PRIVATE
    DECLASH_SHARED_DATA="${DECLASH_SHARED_DATA}"
    DECLASH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DECLASH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

declash_test_suite(engine declash_engine declash_datasets)
if(TARGET declash_io)
  declash_test_suite(io declash_pipeline declash_io declash_datasets HDF5::HDF5)
  # the io suite again with every libhdf5 call behind io's own lock, as for a libhdf5 that is not
  # thread-safe (h5::check asserts that the calling thread holds it)
  gtest_discover_tests(io_tests TEST_PREFIX "hdf5_locked." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 ENVIRONMENT "DECLASH_HDF5_LOCK=1")
endif()
# declash's robot FK against MuJoCo's mj_kinematics (Debian libmujoco-dev), where it is installed
if(TARGET declash_io)
  # found by hand, as perf/ does: Debian 12's mujocoConfig.cmake names a qhull include directory the package lacks
  find_library(DECLASH_TEST_MUJOCO_LIBRARY NAMES mujoco)
  find_path(DECLASH_TEST_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  if(DECLASH_TEST_MUJOCO_LIBRARY AND DECLASH_TEST_MUJOCO_INCLUDE_DIR)
    declash_test_suite(mujoco declash_io ${DECLASH_TEST_MUJOCO_LIBRARY})
    target_include_directories(mujoco_tests SYSTEM PRIVATE ${DECLASH_TEST_MUJOCO_INCLUDE_DIR})
  else()
    add_test(NAME mujoco.reference COMMAND sh -c "echo 'skipped: libmujoco-dev (mujoco/mujoco.h, libmujoco) not found'; exit 77")
    set_tests_properties(mujoco.reference PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()
if(TARGET declash_pipeline AND TARGET declash_io)
  declash_test_suite(pipeline declash_pipeline declash_io declash_datasets)
endif()
# The binary the end-to-end tests spawn. In a cross build (cmake/aarch64-linux-gnu.cmake) it is a script
# that starts declash under the emulator: qemu-user cannot follow an exec without binfmt_misc, which
# containers seldom have, but the kernel runs a shell script natively from the emulated test. Emulated,
# the preflight child runs tens of times slower than native: its deadline is scaled (io/hdf5_preflight.hpp).
set(DECLASH_TEST_EXE "$<TARGET_FILE:declash>")
if(TARGET declash AND CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "\" \"" emulator)
  # named declash in a folder of its own, so that tests which put its folder on PATH find it by name
  set(DECLASH_TEST_EXE "${PROJECT_BINARY_DIR}/emulated/declash")
  set(DECLASH_EMULATED_PREFLIGHT_SCALE 20 CACHE STRING "DECLASH_PREFLIGHT_DEADLINE_SCALE of declash run under the emulator")
  file(GENERATE OUTPUT ${DECLASH_TEST_EXE}
       CONTENT "#!/bin/sh\nexport DECLASH_PREFLIGHT_DEADLINE_SCALE=\"\${DECLASH_PREFLIGHT_DEADLINE_SCALE:-${DECLASH_EMULATED_PREFLIGHT_SCALE}}\"\nexec \"${emulator}\" \"$<TARGET_FILE:declash>\" \"$@\"\n"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()
if(TARGET declash)
  declash_test_suite(cli declash_io declash_datasets HDF5::HDF5)
  if(TARGET cli_tests)
    add_dependencies(cli_tests declash)
    target_compile_definitions(cli_tests PRIVATE DECLASH_EXE="${DECLASH_TEST_EXE}")
    # the progress reporter on its own, with an injected clock (tests/cli/progress_test.cpp)
    target_sources(cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/cli/progress.cpp)
    target_link_libraries(cli_tests PRIVATE spdlog::spdlog)
  endif()
endif()
if(TARGET declash)
  # the committed digests of a generated corpus and its seed repair, run on x86-64 and under qemu-aarch64
  declash_test_suite(portability HDF5::HDF5)
  if(TARGET portability_tests)
    add_dependencies(portability_tests declash)
    target_compile_definitions(portability_tests PRIVATE DECLASH_EXE="${DECLASH_TEST_EXE}")
  endif()
endif()
if(TARGET declash)
  declash_test_suite(reliability declash_io declash_datasets declash_engine HDF5::HDF5)
  if(TARGET reliability_tests)
    add_dependencies(reliability_tests declash)
    target_compile_definitions(reliability_tests PRIVATE DECLASH_EXE="${DECLASH_TEST_EXE}")
  endif()
endif()
if(TARGET declash_report)
  declash_test_suite(report declash_report)
endif()
if(TARGET declash)
  # declash report end to end: its numbers against /stats read with h5py, and its pages in headless
  # Chromium (tests/report/report_page_test.py; exit 77, skipped, when h5py or Chromium is absent)
  find_program(DECLASH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT DECLASH_SYSTEM_PYTHON)
    find_program(DECLASH_SYSTEM_PYTHON python3)
  endif()
  foreach(part numbers browser)
    add_test(NAME report.${part}
             COMMAND ${DECLASH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report/report_page_test.py ${part}
                     ${PROJECT_BINARY_DIR}/report_tests/${part})
    set_tests_properties(report.${part} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                         ENVIRONMENT "DECLASH_EXE=${DECLASH_TEST_EXE}")
  endforeach()
endif()
