# Impact series (issue 5): sweeps on threads and MPI, sweep files, analyses.
# Sets FRAGKIT_SIM_SERIES_SOURCES (added to fragkit_sim by sim/CMakeLists.txt) and
# FRAGKIT_SIM_SERIES_APP_SOURCES (the `sweep` and `analyze` subcommands, for fragsim).
# With Open MPI found, fragkit_sim is compiled with FRAGKIT_HAVE_MPI and links MPI.
set(FRAGKIT_SIM_SERIES_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep_mpi.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/series_analysis.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/series_fits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/snapshot_xdmf.cpp)
set(FRAGKIT_SIM_SERIES_APP_SOURCES ${CMAKE_CURRENT_LIST_DIR}/app/series_commands.cpp)

set(MPI_CXX_SKIP_MPICXX ON)  # C API only (sweep_mpi.cpp defines OMPI_SKIP_MPICXX)
find_package(MPI COMPONENTS CXX)
set(FRAGKIT_SIM_HAVE_MPI ${MPI_CXX_FOUND})
if(MPI_CXX_FOUND AND TARGET fragkit_sim)
  target_link_libraries(fragkit_sim PRIVATE MPI::MPI_CXX)
  set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/sweep_mpi.cpp
    PROPERTIES COMPILE_DEFINITIONS FRAGKIT_HAVE_MPI)
endif()

# F(m) exponent fits in `fragsim analyze` through the fit module's pipeline, when it is built.
if(TARGET fragkit_fit AND TARGET fragkit_sim)
  target_link_libraries(fragkit_sim PRIVATE fragkit::fit)
  set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/series_fits.cpp
    PROPERTIES COMPILE_DEFINITIONS FRAGKIT_SIM_WITH_FIT)
endif()
