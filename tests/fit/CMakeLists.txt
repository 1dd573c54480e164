fragkit_add_catch_test(test_fit
  SOURCES test_fit_estimators.cpp test_fit_pipeline.cpp test_fit_commands.cpp
  LIBS fragkit::fit fragkit::core)
# smallest-xmin floor and the xmin-stability diagnostic (debris peak of the simulations)
fragkit_add_catch_test(test_fit_stability SOURCES test_fit_stability.cpp LIBS fragkit::fit fragkit::core)
