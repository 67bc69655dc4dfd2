# Kernels: pure computation on in-memory arrays, Eigen only.
file(GLOB DECLASH_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The batched SoA kernels are compiled twice, for baseline x86-64 and for x86-64-v3 (AVX2), each
# variant in its own namespace (DECLASH_KERNEL_NS); BatchEngine picks one at construction by cpuid.
# Kernel TUs must not define or odr-use inline functions outside that namespace (see engine/simd.hpp).
set(DECLASH_KERNEL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/fk_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/broadphase_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/energy_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/repair_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/kernel_table_batch.cpp)
list(REMOVE_ITEM DECLASH_ENGINE_SOURCES ${DECLASH_KERNEL_SOURCES})

# -fno-trapping-math lets GCC if-convert the lane selects (min, max, blends) next to divisions; it only
# gives up FP exception flags, never a value: no reassociation, NaN and signed zeros keep IEEE rules.
set(DECLASH_KERNEL_COMMON_FLAGS -fno-trapping-math)
set(DECLASH_KERNEL_VARIANTS baseline avx2)
set(DECLASH_KERNEL_FLAGS_baseline -march=x86-64 -mtune=generic)
set(DECLASH_KERNEL_FLAGS_avx2 -march=x86-64-v3 -mtune=generic)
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
target_compile_definitions(declash_engine PUBLIC EIGEN_MPL2_ONLY)

# The task-parallel part: the only engine code that sees oneTBB.
file(GLOB DECLASH_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp)
if(DECLASH_PIPELINE_SOURCES)
  add_library(declash_pipeline STATIC ${DECLASH_PIPELINE_SOURCES})
  target_link_libraries(declash_pipeline PUBLIC declash_engine TBB::tbb PRIVATE declash_warnings)
endif()
