# Studies tests (this folder is only added when the studies module is built, i.e. with
# both sim and fit): impact series, the largest fragments, the work-precision study and the
# calibration.
include(series.cmake)
include(precision.cmake)
include(calibration.cmake)

fragkit_add_catch_test(test_sim_sweep
  SOURCES test_largest_fragments.cpp
  LIBS fragkit::studies fragkit::core)

# The virtual scanner: exact disc-union areas and coverage, resting pose, layout, page files.
find_package(ZLIB REQUIRED)  # the test's PNG check
fragkit_add_catch_test(test_virtual_scanner
  SOURCES test_virtual_scanner.cpp
  LIBS fragkit::studies fragkit::sim fragkit::core ZLIB::ZLIB)
