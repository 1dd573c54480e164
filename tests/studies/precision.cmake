# Work-precision study: study logic on hand-built
# samples (Verlet's second order, one row per setting, bad options named, atomic outputs)
# and the fragsim precision command's bad-option messages.
if(TARGET fragkit_studies)
  fragkit_add_catch_test(test_sim_precision
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_precision.cpp
    LIBS fragkit::studies fragkit::core)
endif()
if(TARGET fragsim)
  set(_ptmp ${PROJECT_BINARY_DIR}/test-tmp/precision-cli)
  add_test(NAME "precision: refuses a safety factor above 1, naming --safety"
           COMMAND $<TARGET_FILE:fragsim> precision --safety 0.1,1.5 --out ${_ptmp})
  set_tests_properties("precision: refuses a safety factor above 1, naming --safety" PROPERTIES
    PASS_REGULAR_EXPRESSION "--safety = 0.1,1.5.*\\(0, 1\\] \\(1.5 is not\\)")
  add_test(NAME "precision: refuses an unknown integrator, naming --integrators"
           COMMAND $<TARGET_FILE:fragsim> precision --integrators verlet --out ${_ptmp})
  set_tests_properties("precision: refuses an unknown integrator, naming --integrators" PROPERTIES
    PASS_REGULAR_EXPRESSION "--integrators = verlet.*'verlet' is neither")
  add_test(NAME "precision: refuses a non-numeric particle count, naming --particles"
           COMMAND $<TARGET_FILE:fragsim> precision --particles 500,many --out ${_ptmp})
  set_tests_properties("precision: refuses a non-numeric particle count, naming --particles" PROPERTIES
    PASS_REGULAR_EXPRESSION "--particles = 500,many.*'many' is not a number")
  add_test(NAME "precision: refuses one realization, naming --realizations"
           COMMAND $<TARGET_FILE:fragsim> precision --realizations 1 --out ${_ptmp})
  set_tests_properties("precision: refuses one realization, naming --realizations" PROPERTIES
    PASS_REGULAR_EXPRESSION "--realizations = 1.*2 <= K")
  add_test(NAME "precision: refuses all axes off"
           COMMAND $<TARGET_FILE:fragsim> precision --safety none --integrators none --particles none
                   --realizations 0 --out ${_ptmp})
  set_tests_properties("precision: refuses all axes off" PROPERTIES
    PASS_REGULAR_EXPRESSION "at least one axis on")
  add_test(NAME "precision: refuses a negative velocity, naming --velocity"
           COMMAND $<TARGET_FILE:fragsim> precision --velocity=-5 --out ${_ptmp})
  set_tests_properties("precision: refuses a negative velocity, naming --velocity" PROPERTIES
    PASS_REGULAR_EXPRESSION "--velocity = -5.*impact speed > 0 m/s")
  add_test(NAME "precision: bad input exits non-zero"
           COMMAND $<TARGET_FILE:fragsim> precision --velocity -5 --out ${_ptmp})
  set_tests_properties("precision: bad input exits non-zero" PROPERTIES WILL_FAIL TRUE)
endif()
