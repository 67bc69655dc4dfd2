# The HTML report: gathers figures from a check or repair output (through io/) and writes one page.
file(GLOB DECLASH_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(declash_report STATIC ${DECLASH_REPORT_SOURCES})
target_link_libraries(declash_report PUBLIC declash_pipeline declash_io declash_engine PRIVATE declash_warnings)
