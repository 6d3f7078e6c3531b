add_library(structure_core STATIC modal_discretization.cpp plate.cpp fe_model.cpp elements/line_element.cpp
            elements/bar.cpp elements/rod.cpp elements/point_mass.cpp elements/shell.cpp)
target_include_directories(structure_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(structure_core PUBLIC Eigen3::Eigen)

# The plate assembly and the NASTRAN-deck model for the master (ctypes), installed beside the unit
# libraries.
add_library(structure_core_api SHARED plate_api.cpp fe_api.cpp)
set_target_properties(structure_core_api PROPERTIES PREFIX "" OUTPUT_NAME structure_core)
target_link_libraries(structure_core_api PRIVATE structure_core -static-libstdc++ -static-libgcc)
install(TARGETS structure_core_api LIBRARY DESTINATION aeroarma/binaries/linux64)
