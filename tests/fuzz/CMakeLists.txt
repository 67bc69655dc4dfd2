# libFuzzer targets (clang only). Included by the top-level CMakeLists.txt when DECLASH_BUILD_FUZZERS=ON.
# Configure the whole tree with clang and -fsanitize=fuzzer-no-link,address,undefined in CMAKE_CXX_FLAGS
# (tools/fuzz.sh does) so the libraries under test are instrumented; the targets add the fuzzer main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DECLASH_BUILD_FUZZERS needs clang (CC=clang CXX=clang++)")
endif()

foreach(target fuzz_bvh fuzz_hdf5 fuzz_npz fuzz_urdf fuzz_mjcf fuzz_robot_csv)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_link_libraries(${target} PRIVATE declash_io declash_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
