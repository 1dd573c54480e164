# fragkit::sim and fragsim (issue 4). Source lists live in engine.cmake (state, forces,
# integrators, breaking, healing, fragments, run loop) and sample.cmake (packing,
# Delaunay bonds, scene files, run files, the program).
find_package(CGAL REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
set(FRAGKIT_SIM_ENGINE_SOURCES "")
set(FRAGKIT_SIM_SAMPLE_SOURCES "")
set(FRAGKIT_SIM_SERIES_SOURCES "")
include(engine.cmake OPTIONAL)
include(sample.cmake OPTIONAL)

include(series.cmake OPTIONAL)

# Impact series (issue 5): largest fragments, critical velocity, sweeps (series.cmake).
if(TARGET fragkit_sim)
  target_sources(fragkit_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/largest_fragments.cpp
                                     ${FRAGKIT_SIM_SERIES_SOURCES})
endif()
