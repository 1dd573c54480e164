# Impact series tests: sweeps with a fake engine, sweep files, analyses,
# snapshots; MPI with the fake engine and a tiny real sweep under mpirun -np 2.
if(TARGET fragkit_studies)
  fragkit_add_catch_test(test_sim_series
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_series_sweep.cpp ${CMAKE_CURRENT_LIST_DIR}/test_series_analysis.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_series_snapshot.cpp
    LIBS fragkit::studies fragkit::sim fragkit::fit fragkit::core)

  # F(m) fits in particles / m/M0, kmin floor, xmin stability; runs fragsim analyze itself
  fragkit_add_catch_test(test_sim_series_fits
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_series_fits.cpp ${CMAKE_CURRENT_LIST_DIR}/test_tau_trend.cpp
    LIBS fragkit::studies fragkit::sim fragkit::fit fragkit::core)
  target_compile_definitions(test_sim_series_fits PRIVATE FRAGKIT_FRAGSIM="$<TARGET_FILE:fragsim>")
  add_dependencies(test_sim_series_fits fragsim)

  set(_cli fragsim)  # the command-line tests run the program itself
  # a sweep-file comparison (all columns but the wall times)
  add_executable(series_compare ${CMAKE_CURRENT_LIST_DIR}/series_compare.cpp)
  target_link_libraries(series_compare PRIVATE fragkit::studies fragkit::core)

  set(_tiny ${PROJECT_BINARY_DIR}/test-tmp/series-tiny)
  # a clean start, so that the impacts are run rather than resumed from earlier part files
  add_test(NAME "series: clean the tiny sweep folder" COMMAND ${CMAKE_COMMAND} -E rm -rf ${_tiny})
  set_tests_properties("series: clean the tiny sweep folder" PROPERTIES FIXTURES_SETUP series_clean)
  set(_sweep sweep -v 40,80 -k 2 --set sample.target_particles=60 -q)
  add_test(NAME "series: tiny real sweep, 2 threads"
           COMMAND $<TARGET_FILE:${_cli}> ${_sweep} -j 2 -o ${_tiny}/single.h5
                   --parts ${_tiny}/single.parts)
  add_test(NAME "series: analyze the tiny sweep"
           COMMAND $<TARGET_FILE:${_cli}> analyze ${_tiny}/single.h5 --out ${_tiny}/analysis --bootstrap 20)
  set_tests_properties("series: tiny real sweep, 2 threads" PROPERTIES FIXTURES_SETUP series_single FIXTURES_REQUIRED series_clean TIMEOUT 120)
  set_tests_properties("series: analyze the tiny sweep" PROPERTIES FIXTURES_REQUIRED series_single TIMEOUT 60)

  # bad input on the command line: one line on stderr naming the value, non-zero exit
  add_test(NAME "series: sweep refuses a bad velocity list"
           COMMAND $<TARGET_FILE:${_cli}> sweep -v 50,abc -o ${_tiny}/bad.h5)
  set_tests_properties("series: sweep refuses a bad velocity list" PROPERTIES
    PASS_REGULAR_EXPRESSION "SweepParams::velocities = 50,abc.*'abc' is not a number")
  add_test(NAME "series: sweep refuses an unknown scene key"
           COMMAND $<TARGET_FILE:${_cli}> sweep -v 50 --set impact.speed=3 -o ${_tiny}/bad.h5)
  set_tests_properties("series: sweep refuses an unknown scene key" PROPERTIES
    PASS_REGULAR_EXPRESSION "impact.speed")
  add_test(NAME "series: analyze refuses a missing sweep file"
           COMMAND $<TARGET_FILE:${_cli}> analyze ${_tiny}/missing.h5 --out ${_tiny}/missing)
  set_tests_properties("series: analyze refuses a missing sweep file" PROPERTIES
    PASS_REGULAR_EXPRESSION "missing.h5")
  add_test(NAME "series: sweep exits non-zero on bad input"
           COMMAND $<TARGET_FILE:${_cli}> sweep -v 50:40:5 -o ${_tiny}/bad.h5)
  set_tests_properties("series: sweep exits non-zero on bad input" PROPERTIES WILL_FAIL TRUE)

  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_executable(test_sim_series_mpi ${CMAKE_CURRENT_LIST_DIR}/test_series_mpi.cpp)
    target_link_libraries(test_sim_series_mpi PRIVATE fragkit::studies fragkit::core)
    set(_mpirun ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 2)
    add_test(NAME "series: fake sweep under mpirun -np 2 equals the single-process sweep"
             COMMAND ${_mpirun} $<TARGET_FILE:test_sim_series_mpi>)
    add_test(NAME "series: tiny real sweep under mpirun -np 2"
             COMMAND ${_mpirun} $<TARGET_FILE:${_cli}> ${_sweep} -j 1 -o ${_tiny}/mpi.h5 --parts ${_tiny}/mpi.parts)
    add_test(NAME "series: the MPI sweep file equals the threaded one"
             COMMAND $<TARGET_FILE:series_compare> ${_tiny}/single.h5 ${_tiny}/mpi.h5)
    set_tests_properties("series: fake sweep under mpirun -np 2 equals the single-process sweep"
                         PROPERTIES TIMEOUT 60)
    set_tests_properties("series: tiny real sweep under mpirun -np 2" PROPERTIES FIXTURES_SETUP series_mpi FIXTURES_REQUIRED series_clean TIMEOUT 120)
    set_tests_properties("series: the MPI sweep file equals the threaded one"
                         PROPERTIES FIXTURES_REQUIRED "series_single;series_mpi" TIMEOUT 60)
  endif()
endif()

# sweep, analyze, calibrate, precision, scan, scan-check: a bad output path is refused before
# any impact, block or file is run or read, naming the option (the script is the program's).
if(TARGET fragsim)
  add_test(NAME "fragsim sweep, analyze, calibrate, precision, scan: bad output paths refused before the work"
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/sim/output_paths_cli.sh $<TARGET_FILE:fragsim> ${PROJECT_BINARY_DIR}/test-tmp studies)
  set_tests_properties("fragsim sweep, analyze, calibrate, precision, scan: bad output paths refused before the work"
    PROPERTIES PASS_REGULAR_EXPRESSION "output paths CLI \\(studies\\): ok" TIMEOUT 60)
endif()

# Enumerated and counted options are checked by the command line, naming the option, the value
# as typed and the allowed values (a negative count is not read as 2^64 - 3).
if(TARGET fragsim)
  foreach(_case
      "sweep --vary seed|sweep -v 50 -o bad.h5 --vary seed|sweep --vary: seed not in \\{packing,disorder\\}"
      "sweep -k 0|sweep -v 50 -o bad.h5 -k 0|sweep --realizations: a count >= 1, not 0"
      "analyze --bootstrap -3|analyze missing.h5 -o missing --bootstrap -3|analyze --bootstrap: a count >= 0, not -3"
      "analyze --mass-unit kg|analyze missing.h5 -o missing --mass-unit kg|analyze --mass-unit: kg not in \\{auto,particles,mass\\}"
      "calibrate --shear-knob kappa|calibrate --shear-knob kappa|calibrate --shear-knob: kappa not in \\{shear_coefficient,diameter_ratio\\}"
      "scan --dpi -600|scan r.h5 --dpi -600 -o pages|scan --dpi: a resolution > 0 dpi, not -600")
    string(REPLACE "|" ";" _parts "${_case}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _args)
    list(GET _parts 2 _want)
    separate_arguments(_args)
    # one line, then the exit status: 2, a usage error
    add_test(NAME "fragsim ${_name}: refused by the command line, naming the option and value"
      COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:fragsim> ${_args}
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties("fragsim ${_name}: refused by the command line, naming the option and value"
      PROPERTIES PASS_REGULAR_EXPRESSION "^fragsim ${_want}.exit=2" TIMEOUT 20)
  endforeach()
endif()
