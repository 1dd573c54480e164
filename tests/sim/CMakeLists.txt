# Simulation tests (this folder is only added with FRAGKIT_WITH_SIM): engine, sample side
# and program, impact series.
include(engine.cmake)
include(sample.cmake)
include(series.cmake)
include(precision.cmake)
include(render.cmake)
include(calibration.cmake)

fragkit_add_catch_test(test_sim_sweep
  SOURCES test_largest_fragments.cpp
  LIBS fragkit::sim fragkit::table)
