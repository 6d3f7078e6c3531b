add_executable(test_common test_common.c ../logger.c ../resource_uri.c ../data_file.c)
target_include_directories(test_common PRIVATE .. "${FMI_HEADERS}")
target_link_libraries(test_common PRIVATE m)
add_test(NAME common_resource_uri_and_data_file COMMAND test_common "${CMAKE_CURRENT_BINARY_DIR}")

# The variable table and the aerodynamic interface, on a toy unit of the test's own (its unit_api).
add_executable(test_variables test_variables.c ../variables.c ../aero_interface.c ../logger.c ../data_file.c)
target_include_directories(test_variables PRIVATE .. "${FMI_HEADERS}")
target_link_libraries(test_variables PRIVATE m)
add_test(NAME common_variables_and_aero_interface COMMAND test_variables "${CMAKE_CURRENT_BINARY_DIR}")
