# fragkit::sim and fragsim (issues 4 and 5).
find_package(CGAL REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)  # PNG encoder of the rendered pictures (png_writer.cpp)
set(MPI_CXX_SKIP_MPICXX ON)  # C API only (sweep_mpi.cpp defines OMPI_SKIP_MPICXX)
find_package(MPI COMPONENTS CXX)

# Engine: state, beams, contacts, time step, integrators, healing, fragments, run loop.
set(_engine
  src/state.cpp
  src/beam.cpp
  src/beam_block.cpp
  src/contact_block.cpp
  src/contact.cpp
  src/time_step.cpp
  src/engine.cpp
  src/integrator.cpp
  src/fragments.cpp
  src/simulation.cpp)
# The inner loops need no errno from sqrt and no FP traps (NaN checks stay exact: no
# -ffast-math).
set_source_files_properties(${_engine} PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

add_library(fragkit_sim
  ${_engine}
  # sample, scene, run and checkpoint files
  src/packing.cpp
  src/packer_box.cpp
  src/packer_sphere.cpp
  src/delaunay_bonds.cpp
  src/packing_file.cpp
  src/scene_keys.cpp
  src/scene_file.cpp
  src/scene_validate.cpp
  src/run_file.cpp
  src/checkpoint.cpp
  # impact series: sweeps on threads and MPI, sweep files, analyses, snapshots
  src/largest_fragments.cpp
  src/sweep.cpp
  src/sweep_mpi.cpp
  src/sweep_file.cpp
  src/series_analysis.cpp
  src/series_fits.cpp
  # work-precision study (fragsim precision)
  src/precision.cpp
  src/precision_output.cpp
  src/snapshot_xdmf.cpp
  # pictures of a run's final state: software rasterizer, caption font, PNG encoder
  src/render.cpp
  src/render_font.cpp
  src/png_writer.cpp
  # morphology of a final state: flattening, contact zone, meridional cracks (fragsim info)
  src/morphology.cpp
  # calibration: virtual uniaxial test of a bonded block
  src/calibration.cpp)
add_library(fragkit::sim ALIAS fragkit_sim)
target_include_directories(fragkit_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_sim
  PUBLIC fragkit::table Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL tomlplusplus::tomlplusplus fmt::fmt ZLIB::ZLIB)
target_compile_definitions(fragkit_sim PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")
if(MPI_CXX_FOUND)
  target_link_libraries(fragkit_sim PRIVATE MPI::MPI_CXX)
  set_source_files_properties(src/sweep_mpi.cpp PROPERTIES COMPILE_DEFINITIONS FRAGKIT_HAVE_MPI)
endif()
# F(m) exponent fits in `fragsim analyze` through the fit module's pipeline, when it is built.
if(TARGET fragkit_fit)
  target_link_libraries(fragkit_sim PRIVATE fragkit::fit)
  set_source_files_properties(src/series_fits.cpp src/precision.cpp PROPERTIES COMPILE_DEFINITIONS FRAGKIT_SIM_WITH_FIT)
endif()

add_executable(fragsim app/fragsim.cpp app/series_commands.cpp app/precision_command.cpp app/picture_command.cpp
  app/calibrate_command.cpp)
target_link_libraries(fragsim PRIVATE fragkit::sim fragkit::table CLI11::CLI11 fmt::fmt)
target_compile_definitions(fragsim PRIVATE FRAGKIT_VERSION="${PROJECT_VERSION}")
