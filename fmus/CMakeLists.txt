# One generic FMI 2.0 Co-Simulation layer (common/), linked into one shared library per unit: the entry
# points and call sequence (fmi2_cosim.c), the variable table and aeroarma_describe (variables.c), the
# FMU state (fmu_state.c), sharing the private instance.h; the aerodynamic units' common variables
# (aero_interface.c); logging, data files and resource URIs.
set(FMI2_COMMON_SOURCES common/fmi2_cosim.c common/variables.c common/fmu_state.c common/aero_interface.c
    common/logger.c common/data_file.c common/resource_uri.c)
add_library(fmi2_common OBJECT ${FMI2_COMMON_SOURCES})
target_include_directories(fmi2_common PUBLIC common "${FMI_HEADERS}")

# The installed layout is what an FMU needs: aeroarma/binaries/<platform>/<identifier>.so, one
# self-contained library (libstdc++ linked statically) that the FMU builder copies into each FMU.
set(AEROARMA_PLATFORM linux64)
function(add_unit identifier)
  add_library(${identifier} SHARED ${ARGN} $<TARGET_OBJECTS:fmi2_common>)
  set_target_properties(${identifier} PROPERTIES PREFIX "")
  target_include_directories(${identifier} PRIVATE common "${FMI_HEADERS}")
  target_link_libraries(${identifier} PRIVATE Eigen3::Eigen -static-libstdc++ -static-libgcc)
  install(TARGETS ${identifier} LIBRARY DESTINATION aeroarma/binaries/${AEROARMA_PLATFORM})
endfunction()

# The models that two units each step with the same code: the modal structure (structure.fmu, aeroelastic.fmu)
# and the ARX surrogate (arma.fmu, aeroelastic.fmu); a unit that links one gets its objects.
add_library(modal_structure OBJECT structure/modal_structure.cpp)
target_include_directories(modal_structure PUBLIC structure common "${FMI_HEADERS}")
target_link_libraries(modal_structure PUBLIC Eigen3::Eigen structure_core)
add_library(arx_surrogate OBJECT arma/arx_surrogate.cpp)
target_include_directories(arx_surrogate PUBLIC arma common "${FMI_HEADERS}")
target_link_libraries(arx_surrogate PUBLIC Eigen3::Eigen)

add_unit(structure structure/structure.cpp)
target_link_libraries(structure PRIVATE modal_structure)
add_unit(arma arma/arma.cpp)
target_link_libraries(arma PRIVATE arx_surrogate)
# the structure and the ARX surrogate coupled inside one unit by the exact feedthrough order
add_unit(aeroelastic aeroelastic/aeroelastic.cpp)
target_link_libraries(aeroelastic PRIVATE modal_structure arx_surrogate)
add_unit(piston piston/piston.cpp)
add_unit(controller controller/controller.cpp)
add_unit(null null/null.cpp)  # does no work: the floor of bench/master_overhead.py
add_unit(cfd cfd/cfd.cpp)  # the Euler solver (cfd_core) as an aerodynamic unit
target_link_libraries(cfd PRIVATE cfd_solver)
