# The declash command: CLI11 + spdlog wiring io/ to engine/. Everything but main() is a library, which
# the Python module (python/) links too, so both parse parameters and run files with the same code.
find_package(fmt REQUIRED)
file(GLOB DECLASH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DECLASH_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(declash_cli STATIC ${DECLASH_CLI_SOURCES})
target_link_libraries(declash_cli PUBLIC declash_pipeline declash_report declash_io declash_datasets CLI11::CLI11 spdlog::spdlog
                      PRIVATE declash_warnings)
target_compile_definitions(declash_cli PRIVATE
  DECLASH_VERSION="${PROJECT_VERSION}" DECLASH_GIT_COMMIT="${DECLASH_GIT_COMMIT}")
add_executable(declash ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(declash PRIVATE declash_cli declash_warnings)
target_compile_definitions(declash PRIVATE
  DECLASH_VERSION="${PROJECT_VERSION}" DECLASH_GIT_COMMIT="${DECLASH_GIT_COMMIT}")

# repair --mpi (cli/mpi_run.cpp): one part per MPI rank, rank 0 merges. Built when OpenMPI is found
# (Debian libopenmpi-dev); without it --mpi is a usage error naming the missing build.
option(DECLASH_MPI "Build repair --mpi with MPI (OpenMPI) when it is found" ON)
set(DECLASH_HAVE_MPI 0)
# sanitizer builds leave it out: an uninstrumented libmpi's own allocations and threads would be reported
if(DECLASH_MPI AND CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "sanitizer build: repair --mpi is not built")
elseif(DECLASH_MPI)
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    set(DECLASH_HAVE_MPI 1)
    target_link_libraries(declash_cli PRIVATE MPI::MPI_C)
  else()
    message(STATUS "MPI not found: repair --mpi is not built (install libopenmpi-dev)")
  endif()
endif()
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/mpi_run.cpp APPEND PROPERTY COMPILE_DEFINITIONS DECLASH_HAVE_MPI=${DECLASH_HAVE_MPI})
