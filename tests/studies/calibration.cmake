# Calibration tests (virtual uniaxial test): exact answers of a cubic lattice block,
# the block builder and the refused options.
if(TARGET fragkit_studies)
  fragkit_add_catch_test(test_sim_calibration
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_calibration.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_material_fit.cpp
    LIBS fragkit::studies fragkit::core)
endif()

# fragsim calibrate refuses bad options with the option's name and range (before any work).
if(TARGET fragsim)
  add_test(NAME "fragsim calibrate: --mode shear is refused naming the option"
    COMMAND fragsim calibrate --mode shear --out ${PROJECT_BINARY_DIR}/test-tmp/calibrate-cli)
  set_tests_properties("fragsim calibrate: --mode shear is refused naming the option" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim calibrate --mode: shear not in \\{tension,compression\\}" TIMEOUT 20)
  add_test(NAME "fragsim calibrate: a negative --strain-rate is refused naming the range"
    COMMAND fragsim calibrate --strain-rate -5 --out ${PROJECT_BINARY_DIR}/test-tmp/calibrate-cli)
  set_tests_properties("fragsim calibrate: a negative --strain-rate is refused naming the range" PROPERTIES
    PASS_REGULAR_EXPRESSION "strain_rate \\(--strain-rate\\) = -5.*strain_rate >= 0" TIMEOUT 20)
  add_test(NAME "fragsim calibrate: a target Poisson ratio of 0.7 is refused naming the option"
    COMMAND fragsim calibrate --target-youngs 1.3e9 --target-poisson 0.7 --out ${PROJECT_BINARY_DIR}/test-tmp/calibrate-cli)
  set_tests_properties("fragsim calibrate: a target Poisson ratio of 0.7 is refused naming the option" PROPERTIES
    PASS_REGULAR_EXPRESSION "--target-poisson\\) = 0.7.*-1 < poisson_ratio < 0.5" TIMEOUT 20)
  add_test(NAME "fragsim calibrate: --target-youngs without --target-poisson is refused"
    COMMAND fragsim calibrate --target-youngs 1.3e9 --out ${PROJECT_BINARY_DIR}/test-tmp/calibrate-cli)
  set_tests_properties("fragsim calibrate: --target-youngs without --target-poisson is refused" PROPERTIES
    PASS_REGULAR_EXPRESSION "--target-poisson.*given together" TIMEOUT 20)
endif()

# Every subcommand that takes a scene has the shared scene options (scene, --set,
# --packing-unit, --bonds): a bad --packing-unit is refused naming it, before any work.
if(TARGET fragsim)
  foreach(_cmd sweep precision calibrate)
    set(_extra "")
    if(_cmd STREQUAL "sweep")
      set(_extra -v 50)
    endif()
    add_test(NAME "fragsim ${_cmd}: the scene options are shared (a bad --packing-unit is named)"
      COMMAND fragsim ${_cmd} ${_extra} --packing-unit parsec --out ${PROJECT_BINARY_DIR}/test-tmp/scene-options-${_cmd})
    set_tests_properties("fragsim ${_cmd}: the scene options are shared (a bad --packing-unit is named)"
      PROPERTIES PASS_REGULAR_EXPRESSION "--packing-unit = parsec. Violated constraint: m, cm, mm, um" TIMEOUT 20)
  endforeach()
endif()
