fragkit_add_catch_test(test_table
  SOURCES test_fragment_table.cpp test_atomic_output.cpp
  LIBS fragkit::table)
