include(engine.cmake OPTIONAL)
include(sample.cmake OPTIONAL)
include(series.cmake OPTIONAL)

if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_sweep
    SOURCES test_largest_fragments.cpp
    LIBS fragkit::sim fragkit::table)
endif()
