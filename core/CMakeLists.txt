# fragkit::core: the error type, the fragment table and its HDF5/CSV/text forms, the HDF5
# helpers, atomic output and gnuplot. The meeting point of all modules; no GSL, OpenCV or CGAL.
add_library(fragkit_core
  src/error.cpp
  src/atomic_output.cpp
  src/memory.cpp
  src/gnuplot.cpp
  src/hdf5_file.cpp
  src/fragment_table.cpp
  src/fragment_table_hdf5.cpp
  src/fragment_table_text.cpp)
add_library(fragkit::core ALIAS fragkit_core)
target_include_directories(fragkit_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_core PRIVATE hdf5::hdf5 fmt::fmt)
# The one version definition: fragkit/version.hpp, generated from version.hpp.in.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/fragkit/version.hpp @ONLY)
target_include_directories(fragkit_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)

# fragkit::cli: what the programs share on the command line (fragkit/cli.hpp: validators that
# name the option and the value as typed). Header only; for the programs, not the libraries.
add_library(fragkit_cli INTERFACE)
add_library(fragkit::cli ALIAS fragkit_cli)
target_link_libraries(fragkit_cli INTERFACE fragkit::core CLI11::CLI11)
