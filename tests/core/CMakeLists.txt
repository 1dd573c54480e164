# The core module: fragment table (HDF5, CSV, text), atomic output, gnuplot helpers, memory
# guards (the HDF5 C API crafts a file that declares more than it holds).
fragkit_add_catch_test(test_core
  SOURCES test_fragment_table.cpp test_atomic_output.cpp test_gnuplot.cpp test_memory_guard.cpp
  LIBS fragkit::core hdf5::hdf5)
# The programs' shared command line (fragkit/cli.hpp): validators' messages, exit statuses.
fragkit_add_catch_test(test_cli SOURCES test_cli.cpp LIBS fragkit::cli)
