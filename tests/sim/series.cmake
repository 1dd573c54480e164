# Impact series tests (issue 5): sweeps with a fake engine, sweep files, analyses, MPI.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_series
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_series_sweep.cpp ${CMAKE_CURRENT_LIST_DIR}/test_series_analysis.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_series_snapshot.cpp
    LIBS fragkit::sim fragkit::table)

  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_executable(test_sim_series_mpi ${CMAKE_CURRENT_LIST_DIR}/test_series_mpi.cpp)
    target_link_libraries(test_sim_series_mpi PRIVATE fragkit::sim fragkit::table)
    add_test(NAME "test_sim_series_mpi: fake sweep under mpirun -np 2 equals the single-process sweep"
             COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 2
                     $<TARGET_FILE:test_sim_series_mpi>)
    set_tests_properties("test_sim_series_mpi: fake sweep under mpirun -np 2 equals the single-process sweep"
                         PROPERTIES TIMEOUT 60 ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
  endif()
endif()
