# The declash command: CLI11 + spdlog wiring io/ to engine/.
find_package(fmt REQUIRED)
file(GLOB DECLASH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(declash ${DECLASH_CLI_SOURCES})
target_link_libraries(declash PRIVATE declash_pipeline declash_report declash_io declash_datasets CLI11::CLI11 spdlog::spdlog
                      declash_warnings)
target_compile_definitions(declash PRIVATE
  DECLASH_VERSION="${PROJECT_VERSION}" DECLASH_GIT_COMMIT="${DECLASH_GIT_COMMIT}")
