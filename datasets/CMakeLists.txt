# Deterministic synthetic corpora: the README's default dataset, the tests' and the benchmarks' data.
file(GLOB DECLASH_DATASETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT DECLASH_DATASETS_SOURCES)
  return()
endif()
add_library(declash_datasets STATIC ${DECLASH_DATASETS_SOURCES})
target_link_libraries(declash_datasets PUBLIC declash_engine PRIVATE declash_warnings)
