find_package(doctest REQUIRED)
include(doctest)

add_library(test_main OBJECT main.cpp)
target_link_libraries(test_main PUBLIC doctest::doctest)

# One doctest binary per topic: drr_add_test(NAME SOURCES ... LIBS ...)
function(drr_add_test name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${arg_SOURCES} $<TARGET_OBJECTS:test_main>)
  target_link_libraries(${name} PRIVATE doctest::doctest ${arg_LIBS})
  doctest_discover_tests(${name})
endfunction()

drr_add_test(test_core SOURCES test_siddon.cpp LIBS drr_core)
