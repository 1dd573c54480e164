# Engine sources of fragkit::sim (state, beams, contacts, time step, integrators, healing,
# fragments, run loop). sample.cmake builds the fragkit_sim target from this list and its
# own; until it exists, the target is defined here so the engine builds on its own.
set(FRAGKIT_SIM_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/state.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/beam.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/contact.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/time_step.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/engine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/integrator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fragments.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/simulation.cpp)

if(NOT EXISTS ${CMAKE_CURRENT_LIST_DIR}/sample.cmake AND NOT TARGET fragkit_sim)
  add_library(fragkit_sim ${FRAGKIT_SIM_ENGINE_SOURCES})
  add_library(fragkit::sim ALIAS fragkit_sim)
  target_include_directories(fragkit_sim PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
  target_link_libraries(fragkit_sim PUBLIC fragkit::table PRIVATE OpenMP::OpenMP_CXX)
endif()

# The inner loops need no errno from sqrt and no FP traps (NaN checks stay exact: no
# -ffast-math).
set_source_files_properties(${FRAGKIT_SIM_ENGINE_SOURCES} PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
