# fragkit::studies: what joins the simulation and the fits: impact series (sweeps on threads
# and MPI, sweep files, analyses and F(m) fits), the largest fragments, the work-precision
# study and the calibration (virtual uniaxial test). Built only when sim and fit both are.
find_package(OpenMP REQUIRED)
find_package(CGAL REQUIRED)  # convex hull of a fragment's particles (resting.cpp)
set(MPI_CXX_SKIP_MPICXX ON)  # C API only (sweep_mpi.cpp defines OMPI_SKIP_MPICXX)
find_package(MPI COMPONENTS CXX)

add_library(fragkit_studies
  # impact series: sweeps on threads and MPI, sweep files, analyses, F(m) fits
  src/largest_fragments.cpp
  src/sweep.cpp
  src/sweep_mpi.cpp
  src/sweep_file.cpp
  src/series_analysis.cpp
  src/series_fits.cpp
  src/tau_trend.cpp
  # work-precision study (fragsim precision)
  src/precision.cpp
  src/precision_output.cpp
  # calibration: virtual uniaxial test of a bonded block
  src/calibration.cpp
  # virtual scanner: fragments at rest on the glass, exact union-of-discs projections, pages,
  # and the check of the scanner step (fragscan run as a program: no OpenCV here)
  src/disc_union.cpp
  src/resting.cpp
  src/virtual_scanner.cpp
  src/scan_check.cpp
  # inverse calibration: micro-parameters for a material's E, nu and bulk density
  src/material_fit.cpp)
add_library(fragkit::studies ALIAS fragkit_studies)
target_include_directories(fragkit_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_studies
  PUBLIC fragkit::sim fragkit::core
  PRIVATE fragkit::fit fmt::fmt OpenMP::OpenMP_CXX CGAL::CGAL)
if(MPI_CXX_FOUND)
  target_link_libraries(fragkit_studies PRIVATE MPI::MPI_CXX)
  set_source_files_properties(src/sweep_mpi.cpp PROPERTIES COMPILE_DEFINITIONS FRAGKIT_HAVE_MPI)
endif()

# The studies' fragsim subcommands (the program itself is defined in sim/CMakeLists.txt).
target_sources(fragsim PRIVATE app/study_commands.cpp app/series_commands.cpp app/precision_command.cpp
                               app/calibrate_command.cpp app/scan_commands.cpp)
target_include_directories(fragsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(fragsim PRIVATE fragkit::studies)
