# End-to-end tests through the programs: image -> table -> fit, scene -> table -> fit.
set(_pipeline ${CMAKE_CURRENT_SOURCE_DIR}/pipeline.sh)
set(_data ${PROJECT_SOURCE_DIR}/data-samples)
set(_tmp ${PROJECT_BINARY_DIR}/test-tmp)
if(FRAGKIT_WITH_IMAGING AND TARGET fragscan)
  add_test(NAME "integration: scan -> table -> fit recovers the generator's tau"
           COMMAND bash ${_pipeline} scan $<TARGET_FILE:fragscan> $<TARGET_FILE:fragfit> ${_data} ${_tmp})
endif()
if(FRAGKIT_WITH_SIM AND TARGET fragsim)
  add_test(NAME "integration: scene -> run file -> fit and compare"
           COMMAND bash ${_pipeline} scene $<TARGET_FILE:fragsim> $<TARGET_FILE:fragfit> ${_data} ${_tmp})
  set_tests_properties("integration: scene -> run file -> fit and compare" PROPERTIES TIMEOUT 600)
endif()
if(TARGET fragsim AND TARGET fragscan AND TARGET fragkit_studies)
  # without the imaging module (no fragscan) the test does not exist: nothing to skip at run time
  add_test(NAME "integration: simulation -> virtual scan -> fragscan finds every fragment once, sum w^1.5 within 1 %"
           COMMAND bash ${_pipeline} vscan $<TARGET_FILE:fragsim> $<TARGET_FILE:fragfit> ${_data} ${_tmp}
                   $<TARGET_FILE:fragscan>)
  set_tests_properties("integration: simulation -> virtual scan -> fragscan finds every fragment once, sum w^1.5 within 1 %"
                       PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
