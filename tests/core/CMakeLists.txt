# The core module: fragment table (HDF5, CSV, text), atomic output, gnuplot helpers.
fragkit_add_catch_test(test_core
  SOURCES test_fragment_table.cpp test_atomic_output.cpp test_gnuplot.cpp
  LIBS fragkit::core)
