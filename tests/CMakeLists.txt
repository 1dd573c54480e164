find_package(Catch2 REQUIRED)
include(Catch)

# fragkit_add_catch_test(<target> SOURCES <files...> LIBS <targets...>)
# One Catch2 executable; its test cases become ctest tests. Cases tagged [slow] get the
# ctest label "slow", which CI leaves out (ctest -LE slow) and `ctest -L slow` runs.
# Tests find data through FRAGKIT_DATA_DIR, never the working directory.
function(fragkit_add_catch_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain ${A_LIBS})
  target_compile_definitions(${name} PRIVATE
    FRAGKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data-samples"
    FRAGKIT_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp")
  # -w NoTests: a ctest test whose filter matches no case fails (Catch2 v2 exits 0 otherwise);
  # catch_discover_tests splits names at ';', so test case names must not contain one.
  catch_discover_tests(${name} TEST_SPEC "~[slow]" TEST_PREFIX "${name}: " EXTRA_ARGS -w NoTests)
  catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "${name} (slow): " EXTRA_ARGS -w NoTests
                       PROPERTIES LABELS slow)
endfunction()

add_subdirectory(core)
if(FRAGKIT_WITH_FIT)
  add_subdirectory(fit)
endif()
if(FRAGKIT_WITH_IMAGING)
  add_subdirectory(imaging)
endif()
if(FRAGKIT_WITH_SIM)
  add_subdirectory(sim)
endif()
if(FRAGKIT_BUILD_STUDIES)
  add_subdirectory(studies)
endif()
if(FRAGKIT_WITH_FIT AND (FRAGKIT_WITH_IMAGING OR FRAGKIT_WITH_SIM))
  add_subdirectory(integration)
endif()
if(FRAGKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
