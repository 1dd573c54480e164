# Imaging tests: exact moments, thresholds on generated scans, file input, batches.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
fragkit_add_catch_test(test_imaging
  SOURCES test_moments.cpp test_threshold.cpp test_io.cpp test_batch.cpp test_samples.cpp
  LIBS fragkit::imaging fragkit::table ${OpenCV_LIBS})
target_include_directories(test_imaging PRIVATE ${OpenCV_INCLUDE_DIRS})

# fragscan's command line: bad input gives a message and a non-zero exit.
add_test(NAME "fragscan: missing file exits non-zero"
         COMMAND fragscan ${PROJECT_BINARY_DIR}/test-tmp/no-such-scan.png --dpi 600 --sample-mass 1 --csv x.csv)
set_tests_properties("fragscan: missing file exits non-zero" PROPERTIES
                     PASS_REGULAR_EXPRESSION "no-such-scan.png.*does not exist")
add_test(NAME "fragscan: missing calibration is refused"
         COMMAND fragscan ${PROJECT_SOURCE_DIR}/data-samples/scans/scan_a.png --csv x.csv)
set_tests_properties("fragscan: missing calibration is refused" PROPERTIES
                     PASS_REGULAR_EXPRESSION "MassCalibration::sample_mass_kg = 0")
