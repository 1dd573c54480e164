# fragkit::sim and fragsim: the bonded-particle engine, sample preparation (packers, bonds,
# scenes), io/ (run file, checkpoint, XDMF snapshots, packing files) and render/ (pictures of
# a final state). Depends on core only.
find_package(CGAL REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)  # PNG encoder of the rendered pictures (render/png_writer.cpp)

# Engine: state, beams, contacts, time step, integrators, healing, fragments, run loop.
set(_engine
  src/state.cpp
  src/beam.cpp
  src/beam_block.cpp
  src/contact_block.cpp
  src/contact.cpp
  src/time_step.cpp
  src/engine.cpp
  src/engine_state.cpp
  src/engine_forces.cpp
  src/integrator.cpp
  src/fragments.cpp
  src/stop_rule.cpp
  src/simulation.cpp)
# The inner loops need no errno from sqrt and no FP traps (NaN checks stay exact: no
# -ffast-math).
set_source_files_properties(${_engine} PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

add_library(fragkit_sim
  ${_engine}
  # sample preparation and scenes
  src/packing.cpp
  src/bond_gaps.cpp
  src/sample_density.cpp
  src/packer_box.cpp
  src/packer_sphere.cpp
  src/delaunay_bonds.cpp
  src/scene_keys.cpp
  src/scene_file.cpp
  src/scene_validate.cpp
  # morphology of a final state: flattening, contact zone, meridional cracks (fragsim info)
  src/morphology.cpp
  # io: packing, run, checkpoint and XDMF snapshot files
  src/io/packing_file.cpp
  src/io/run_file.cpp
  src/io/checkpoint.cpp
  src/io/snapshot_xdmf.cpp
  # render: pictures of a run's final state (software rasterizer, caption font, PNG encoder)
  src/render/render.cpp
  src/render/damage.cpp
  src/render/render_font.cpp
  src/render/png_writer.cpp)
add_library(fragkit::sim ALIAS fragkit_sim)
target_include_directories(fragkit_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_sim
  PUBLIC fragkit::core Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL tomlplusplus::tomlplusplus fmt::fmt ZLIB::ZLIB)

# fragsim; the studies module adds its subcommands (sweep, analyze, precision, calibrate)
# to this target when it is built (studies/CMakeLists.txt), otherwise it has none.
add_executable(fragsim app/fragsim.cpp app/picture_command.cpp app/scene_options.cpp)
target_include_directories(fragsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(fragsim PRIVATE fragkit::sim fragkit::core fragkit::cli fmt::fmt)
if(NOT FRAGKIT_BUILD_STUDIES)
  target_sources(fragsim PRIVATE app/no_study_commands.cpp)
endif()
