# Kernels: pure computation on in-memory arrays, Eigen only.
file(GLOB DECLASH_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/methods/*.cpp)
# each repair method's batch kernel (engine/methods/<name>_kernel.cpp) is a kernel TU too
file(GLOB DECLASH_METHOD_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/methods/*_kernel.cpp)

# On x86-64 the batched SoA kernels are compiled twice, for baseline x86-64 and for x86-64-v3 (AVX2),
# each variant in its own namespace (DECLASH_KERNEL_NS); BatchEngine picks one at construction by cpuid.
# Kernel TUs must not define or odr-use inline functions outside that namespace (see engine/simd.hpp).
# Elsewhere (aarch64, ...) only the baseline variant exists, built for the target's default ISA (on
# aarch64 that is ARMv8-A, whose Advanced SIMD GCC uses for the same vector code), and
# DECLASH_KERNEL_AVX2 is 0. Either way -ffp-contract=off (top-level CMakeLists.txt) holds: GCC contracts
# a*b+c into an FMA by default on aarch64, which would change the bits.
set(DECLASH_KERNEL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/fk_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/broadphase_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/energy_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/repair_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_constraints_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/kernel_table_batch.cpp
  ${DECLASH_METHOD_KERNEL_SOURCES})
list(REMOVE_ITEM DECLASH_ENGINE_SOURCES ${DECLASH_KERNEL_SOURCES})

# -fno-trapping-math lets GCC if-convert the lane selects (min, max, blends) next to divisions; it only
# gives up FP exception flags, never a value: no reassociation, NaN and signed zeros keep IEEE rules.
set(DECLASH_KERNEL_COMMON_FLAGS -fno-trapping-math)
if(DECLASH_TARGET_X86_64)
  set(DECLASH_KERNEL_VARIANTS baseline avx2)
  set(DECLASH_KERNEL_FLAGS_baseline -march=x86-64 -mtune=generic)
  set(DECLASH_KERNEL_FLAGS_avx2 -march=x86-64-v3 -mtune=generic)
  set(DECLASH_KERNEL_AVX2 1)
else()
  set(DECLASH_KERNEL_VARIANTS baseline)
  set(DECLASH_KERNEL_FLAGS_baseline)
  set(DECLASH_KERNEL_AVX2 0)
endif()
set(DECLASH_KERNEL_OBJECTS)
foreach(isa IN LISTS DECLASH_KERNEL_VARIANTS)
  add_library(declash_kernels_${isa} OBJECT ${DECLASH_KERNEL_SOURCES})
  target_compile_options(declash_kernels_${isa} PRIVATE ${DECLASH_KERNEL_COMMON_FLAGS} ${DECLASH_KERNEL_FLAGS_${isa}})
  target_compile_definitions(declash_kernels_${isa} PRIVATE
    DECLASH_KERNEL_NS=isa_${isa} DECLASH_KERNEL_TABLE=batch_kernels_${isa}
    DECLASH_KERNEL_ISA_NAME="${isa}" EIGEN_MPL2_ONLY)
  target_link_libraries(declash_kernels_${isa} PRIVATE declash_warnings)
  set_target_properties(declash_kernels_${isa} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  list(APPEND DECLASH_KERNEL_OBJECTS $<TARGET_OBJECTS:declash_kernels_${isa}>)
endforeach()

add_library(declash_engine STATIC ${DECLASH_ENGINE_SOURCES} ${DECLASH_KERNEL_OBJECTS})
target_link_libraries(declash_engine PUBLIC Eigen3::Eigen PRIVATE declash_warnings)
# DECLASH_KERNEL_AVX2: 1 when the avx2 variant (batch_kernels_avx2) is linked in, for the dispatch and tests
target_compile_definitions(declash_engine PUBLIC EIGEN_MPL2_ONLY DECLASH_KERNEL_AVX2=${DECLASH_KERNEL_AVX2})

# The task-parallel part: the only engine code that sees oneTBB.
file(GLOB DECLASH_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp)
if(DECLASH_PIPELINE_SOURCES)
  add_library(declash_pipeline STATIC ${DECLASH_PIPELINE_SOURCES})
  target_link_libraries(declash_pipeline PUBLIC declash_engine TBB::tbb PRIVATE declash_warnings)
endif()
