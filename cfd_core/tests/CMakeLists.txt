# cfd_core's unit tests, one program per part: tests/test_<part>.cpp checks <part>.hpp (as MFEM's
# tests/unit mirror its sources), each a ctest; a new test file joins by its name. The target
# cfd_core_tests builds them all (the Makefile's `test`).
file(GLOB CFD_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_custom_target(cfd_core_tests)
foreach(source ${CFD_CORE_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REPLACE "test_" "" part ${name})
  add_executable(test_cfd_${part} ${source})
  target_link_libraries(test_cfd_${part} PRIVATE cfd_solver)
  add_test(NAME cfd_${part} COMMAND test_cfd_${part})
  add_dependencies(cfd_core_tests test_cfd_${part})
endforeach()
