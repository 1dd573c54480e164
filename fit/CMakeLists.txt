# fragkit::table: the fragment table, the error type and HDF5/atomic-output helpers.
add_library(fragkit_table
  src/error.cpp
  src/atomic_output.cpp
  src/gnuplot.cpp
  src/hdf5_file.cpp
  src/fragment_table.cpp
  src/fragment_table_hdf5.cpp
  src/fragment_table_text.cpp)
add_library(fragkit::table ALIAS fragkit_table)
target_include_directories(fragkit_table PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_table PRIVATE hdf5::hdf5 fmt::fmt)
target_compile_definitions(fragkit_table PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")

if(FRAGKIT_WITH_FIT)
  find_package(GSL REQUIRED)
  find_package(Threads REQUIRED)
  add_library(fragkit_fit
    src/sample.cpp
    src/numeric.cpp
    src/continuous.cpp
    src/discrete.cpp
    src/xmin_scan.cpp
    src/alternatives.cpp
    src/draw.cpp
    src/generate.cpp
    src/bootstrap.cpp
    src/binned.cpp
    src/pipeline.cpp
    src/xmin_stability.cpp
    src/plot.cpp
    src/commands.cpp)
  add_library(fragkit::fit ALIAS fragkit_fit)
  target_include_directories(fragkit_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fragkit_fit PUBLIC fragkit::table PRIVATE GSL::gsl fmt::fmt Threads::Threads)

  add_executable(fragfit app/fragfit.cpp)
  target_link_libraries(fragfit PRIVATE fragkit::fit fragkit::table CLI11::CLI11 fmt::fmt GSL::gsl)
  target_compile_definitions(fragfit PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")
endif()
