# Calibration tests (virtual uniaxial test): exact answers of a cubic lattice block,
# the block builder and the refused options.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_calibration
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_calibration.cpp
    LIBS fragkit::sim fragkit::table)
endif()
