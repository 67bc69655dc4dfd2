# Kernels: pure computation on in-memory arrays, Eigen only.
file(GLOB DECLASH_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(declash_engine STATIC ${DECLASH_ENGINE_SOURCES})
target_link_libraries(declash_engine PUBLIC Eigen3::Eigen PRIVATE declash_warnings)
target_compile_definitions(declash_engine PUBLIC EIGEN_MPL2_ONLY)

# The task-parallel part: the only engine code that sees oneTBB.
file(GLOB DECLASH_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp)
if(DECLASH_PIPELINE_SOURCES)
  add_library(declash_pipeline STATIC ${DECLASH_PIPELINE_SOURCES})
  target_link_libraries(declash_pipeline PUBLIC declash_engine TBB::tbb PRIVATE declash_warnings)
endif()
