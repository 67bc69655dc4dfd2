# `import declash`: a pybind11 module over the same engine, io and CLI code as the declash command.
# Built for Debian's /usr/bin/python3 (whose numpy is python3-numpy), not whatever python3 is first on PATH.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "declash Python module: skipped (needs pybind11-dev and python3-dev)")
  return()
endif()

set(DECLASH_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/declash)
file(GLOB DECLASH_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_declash ${DECLASH_PYTHON_SOURCES})
target_link_libraries(_declash PRIVATE declash_cli declash_warnings)
target_compile_definitions(_declash PRIVATE DECLASH_VERSION="${PROJECT_VERSION}")
set_target_properties(_declash PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${DECLASH_PYTHON_PACKAGE})
# the pure-Python half, copied beside the extension so that the build tree is an importable package
file(GLOB DECLASH_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/declash/*)
foreach(file IN LISTS DECLASH_PYTHON_FILES)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${DECLASH_PYTHON_PACKAGE}/${name} COPYONLY)
endforeach()

# `cmake --install build/release --component python` puts the package where Debian's python3 finds it
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib', 'posix_local') if 'posix_local' in sysconfig.get_scheme_names() else sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE DECLASH_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(DECLASH_PYTHON_INSTALL_DIR "${DECLASH_PYTHON_SITE}" CACHE PATH "Where `cmake --install --component python` puts the declash package")
install(TARGETS _declash LIBRARY DESTINATION ${DECLASH_PYTHON_INSTALL_DIR}/declash COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${DECLASH_PYTHON_FILES} DESTINATION ${DECLASH_PYTHON_INSTALL_DIR}/declash COMPONENT python EXCLUDE_FROM_ALL)

if(DECLASH_BUILD_TESTS)
  # pytest from Debian (python3-pytest), on the build tree's package; the examples run as tests too
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                   ${CMAKE_SOURCE_DIR}/examples)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};DECLASH_EXE=$<TARGET_FILE:declash>;DECLASH_SHARED_DATA=${DECLASH_SHARED_DATA};PYTHONDONTWRITEBYTECODE=1")
endif()
