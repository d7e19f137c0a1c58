# One gtest binary per component; ctest labels pick the sets:
#   unit  fast, in-process (the before-push set: ctest -L unit)
#   e2e   real daemons and clients over DDS on loopback
#   slow  anything that trains or generates for more than a few seconds
function(clasp_test name)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CLASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             CLASP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABEL}" TIMEOUT ${T_TIMEOUT})
endfunction()

# Test doubles of the service's engines (tests/support/engine_doubles.h), for the server, client,
# e2e and benchmark code.
if(TARGET clasp_server)
  add_library(clasp_engine_doubles STATIC support/engine_doubles.cpp)
  target_link_libraries(clasp_engine_doubles PUBLIC clasp_server)
  clasp_test(support_engine_doubles_test SOURCES support/engine_doubles_test.cpp LIBS clasp_engine_doubles)
endif()

foreach(module IN LISTS CLASP_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()
if(CLASP_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# The house rules (file and function length, no history or machine paths outside docs/notebook.md).
add_test(NAME layout_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(layout_test PROPERTIES LABELS unit TIMEOUT 120)
