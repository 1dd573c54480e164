fragkit_add_catch_test(test_fit
  SOURCES test_fit_estimators.cpp test_fit_pipeline.cpp test_fit_commands.cpp test_fit_xmin.cpp
  LIBS fragkit::fit fragkit::core)
target_compile_definitions(test_fit PRIVATE FRAGKIT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# the xmin tests check a private numerical helper of the scan (fit/src/numeric.hpp)
target_include_directories(test_fit PRIVATE ${PROJECT_SOURCE_DIR}/fit/src)
# Real count data: Moby Dick word frequencies as shipped by R poweRlaw (read at test time,
# not redistributed); skipped without Rscript and poweRlaw.
add_test(NAME "fit: moby word counts, same xmin and exponent as poweRlaw"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/poweRlaw_moby.sh $<TARGET_FILE:fragfit>)
set_tests_properties("fit: moby word counts, same xmin and exponent as poweRlaw"
                     PROPERTIES SKIP_RETURN_CODE 77)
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

# A bad output path is refused before any fitting (no report line "<table>: n = ..."), naming it.
if(TARGET fragfit)
  add_test(NAME "fragfit: an output that is a folder is refused before the fit"
    COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:fragfit> fit
      ${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5 --bootstrap 1000
      --csv ${PROJECT_SOURCE_DIR}/data-samples/tables)
  set_tests_properties("fragfit: an output that is a folder is refused before the fit" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragfit: fit --csv: cannot write '[^']*tables': it is a folder, expected a file name.exit=1"
    FAIL_REGULAR_EXPRESSION ": n = ")
  add_test(NAME "fragfit: an output in an unwritable folder is refused before the fit"
    COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:fragfit> compare
      ${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5
      ${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5 --out /sys/compare)
  set_tests_properties("fragfit: an output in an unwritable folder is refused before the fit" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragfit: compare --out: cannot write '/sys/compare': the folder '/sys/compare' cannot be created in '/sys'.*exit=1"
    FAIL_REGULAR_EXPRESSION "tension_tau1.9 \\|")
endif()

# Enumerated options are checked by the command line: the value as typed and the allowed ones.
if(TARGET fragfit)
  add_test(NAME "fragfit: --model banana is refused listing the models"
    COMMAND fragfit fit ${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5 --model banana)
  set_tests_properties("fragfit: --model banana is refused listing the models" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragfit fit --model: banana not in \\{auto,powerlaw,truncated,cutoff,all\\}")
  add_test(NAME "fragfit: generate --kind gauss is refused listing the kinds"
    COMMAND fragfit generate --kind gauss --out ${PROJECT_BINARY_DIR}/test-tmp/gauss.csv)
  add_test(NAME "fragfit: --xmin -1 is refused as typed"
    COMMAND fragfit fit ${PROJECT_SOURCE_DIR}/data-samples/tables/tension_tau1.9.h5 --xmin -1)
  set_tests_properties("fragfit: --xmin -1 is refused as typed" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragfit fit --xmin: auto or a value > 0, not -1")
  set_tests_properties("fragfit: generate --kind gauss is refused listing the kinds" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragfit generate --kind: gauss not in \\{powerlaw,truncated,cutoff,lognormal,exponential\\}")
endif()
