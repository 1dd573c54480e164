fragkit_add_catch_test(test_fit
  SOURCES test_fit_estimators.cpp test_fit_pipeline.cpp test_fit_commands.cpp
  LIBS fragkit::fit fragkit::core)
# smallest-xmin floor and the xmin-stability diagnostic (debris peak of the simulations)
fragkit_add_catch_test(test_fit_stability SOURCES test_fit_stability.cpp LIBS fragkit::fit fragkit::core)

# A negative count is refused as typed, naming the option (it used to wrap around to 2^64 - 3).
if(TARGET fragfit)
  add_test(NAME "fragfit: --bootstrap -3 is refused naming the option and the value"
    COMMAND sh -c "if '$<TARGET_FILE:fragfit>' fit '${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5' --bootstrap -3; then exit 1; fi"
  )
  set_tests_properties("fragfit: --bootstrap -3 is refused naming the option and the value" PROPERTIES
    PASS_REGULAR_EXPRESSION "--bootstrap: a count >= 0, not -3")
endif()
