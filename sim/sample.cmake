# sim-sample: packer, Delaunay bonds, packing / scene / run files, and the fragsim program.
# NOTE for sim-engine: this file creates the library target fragkit_sim (alias fragkit::sim)
# from ${FRAGKIT_SIM_ENGINE_SOURCES} ${FRAGKIT_SIM_SAMPLE_SOURCES}. engine.cmake (included
# before) only needs to set FRAGKIT_SIM_ENGINE_SOURCES; if it already created fragkit_sim,
# the sample sources and link libraries are added to that target instead.
set(FRAGKIT_SIM_SAMPLE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/packing.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/packer_box.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/packer_sphere.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/delaunay_bonds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/packing_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_keys.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_validate.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/run_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/checkpoint.cpp)

if(TARGET fragkit_sim)
  target_sources(fragkit_sim PRIVATE ${FRAGKIT_SIM_SAMPLE_SOURCES})
else()
  add_library(fragkit_sim ${FRAGKIT_SIM_ENGINE_SOURCES} ${FRAGKIT_SIM_SAMPLE_SOURCES})
  add_library(fragkit::sim ALIAS fragkit_sim)
endif()
target_include_directories(fragkit_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_sim
  PUBLIC fragkit::table Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(fragkit_sim PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")

add_executable(fragsim ${CMAKE_CURRENT_SOURCE_DIR}/app/fragsim.cpp)
target_link_libraries(fragsim PRIVATE fragkit::sim fragkit::table CLI11::CLI11 fmt::fmt)
target_compile_definitions(fragsim PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")

# The impact-series subcommands (series.cmake, included after this file) join fragsim at
# the end of this directory, when FRAGKIT_SIM_SERIES_APP_SOURCES is known.
function(fragkit_sim_add_series_app)
  if(FRAGKIT_SIM_SERIES_APP_SOURCES)
    target_sources(fragsim PRIVATE ${FRAGKIT_SIM_SERIES_APP_SOURCES})
    target_include_directories(fragsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
    target_compile_definitions(fragsim PRIVATE FRAGKIT_SIM_SERIES_COMMANDS)
  endif()
endfunction()
cmake_language(DEFER CALL fragkit_sim_add_series_app)
