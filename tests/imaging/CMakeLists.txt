# Imaging tests: exact moments, thresholds on generated scans, file input, batches.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
fragkit_add_catch_test(test_imaging
  SOURCES test_moments.cpp test_threshold.cpp test_io.cpp test_batch.cpp test_samples.cpp
  LIBS fragkit::imaging fragkit::core ${OpenCV_LIBS})
target_include_directories(test_imaging PRIVATE ${OpenCV_INCLUDE_DIRS})

# fragscan's command line. fragscan_cli_test(<name> <regex> <args...>) runs fragscan and
# passes when its output and exit code (printed as "exit=N") match the regex.
function(fragscan_cli_test name regex)
  add_test(NAME "fragscan: ${name}"
           COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:fragscan> ${ARGN})
  set_tests_properties("fragscan: ${name}" PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
endfunction()

set(_scans ${PROJECT_SOURCE_DIR}/data-samples/scans)
set(_out ${PROJECT_BINARY_DIR}/test-tmp/fragscan)
fragscan_cli_test("sample scans to HDF5 and CSV tables" "batch: 100 fragments, mass 0.0126 kg.*exit=0"
  ${_scans}/scan_a.png ${_scans}/scan_b.tif ${_scans}/scan_c.jpg --sample-mass 0.0126
  --out ${_out}/scans.h5 --csv ${_out}/scans.csv --overlay ${_out}/overlays --shape-table ${_out}/shape.csv)
fragscan_cli_test("missing file exits non-zero" "no-such-scan.png.*does not exist.*exit=1"
  ${_out}/no-such-scan.png --dpi 600 --sample-mass 1 --csv ${_out}/x.csv)
# --quiet: the warning is the only output, once
fragscan_cli_test("without a calibration: analysed with relative masses and one warning"
  "^fragscan: warning: no --sample-mass[^:]*: masses are not calibrated[^:]*left NaN.exit=0"
  ${_scans}/scan_a.png --dpi 600 --csv ${_out}/uncalibrated.csv --quiet)
fragscan_cli_test("m0 without a calibration is refused" "MassCalibration::m0_kg = 1.*needs a mass calibration.*exit=2"
  ${_scans}/scan_a.png --m0 1 --csv ${_out}/x.csv)
fragscan_cli_test("a file that is no image is refused" "README.md.*not a PNG, TIFF or JPEG.*exit=1"
  ${_scans}/README.md --sample-mass 1 --csv ${_out}/x.csv)
fragscan_cli_test("bad threshold is refused" "^fragscan --threshold: auto or a grey level >= 0, not half.exit=2"
  ${_scans}/scan_a.png --threshold half --sample-mass 1 --csv ${_out}/x.csv)
# Numbers with a range and enumerated options are checked by the command line, naming the
# option and the value as typed (not MassCalibration::sample_mass_kg or ScanParams::dpi).
fragscan_cli_test("a negative --dpi is refused as typed" "^fragscan --dpi: a resolution > 0 dpi, not -600.exit=2"
  ${_scans}/scan_a.png --dpi -600 --sample-mass 1 --csv ${_out}/x.csv)
fragscan_cli_test("--sample-mass 0 is refused as typed" "^fragscan --sample-mass: a mass > 0 kg, not 0.exit=2"
  ${_scans}/scan_a.png --sample-mass 0 --csv ${_out}/x.csv)
fragscan_cli_test("an unknown --labeller is refused listing the labellers"
  "^fragscan --labeller: cv not in \\{runs,opencv\\}.exit=2" ${_scans}/scan_a.png --labeller cv --csv ${_out}/x.csv)
fragscan_cli_test("--connectivity 6 is refused listing 4 and 8" "^fragscan --connectivity: 6 not in \\{4,8\\}.exit=2"
  ${_scans}/scan_a.png --connectivity 6 --csv ${_out}/x.csv)
fragscan_cli_test("no output is refused" "^fragscan: no output: give --out TABLE.h5 and/or --csv TABLE.csv.exit=2"
  ${_scans}/scan_a.png --sample-mass 1)
# A bad output path is refused before the first scan is analysed (no "[1/1] ..." progress
# line), naming the option: an existing folder, a folder that cannot be created (under a
# file) and a folder no file can be created in (/sys, which root cannot write either).
fragscan_cli_test("an output that is a folder is refused before the analysis"
  "fragscan --csv: cannot write '[^']*scans': it is a folder, expected a file name.exit=1"
  ${_scans}/scan_a.png --sample-mass 1 --csv ${_scans})
fragscan_cli_test("an output under a file is refused before the analysis"
  "fragscan --out: cannot write '[^']*README.md/t/x.h5': the folder '[^']*' cannot be created: '[^']*README.md' is not a folder.exit=1"
  ${_scans}/scan_a.png --sample-mass 1 --out ${_scans}/README.md/t/x.h5)
fragscan_cli_test("an output in an unwritable folder is refused before the analysis"
  "fragscan --summary: cannot write '/sys/summary.csv': no file can be created in the folder '/sys'.*exit=1"
  ${_scans}/scan_a.png --sample-mass 1 --csv ${_out}/ok.csv --summary /sys/summary.csv)
fragscan_cli_test("an overlay folder that cannot be created is refused before the analysis"
  "fragscan --overlay: cannot write '/sys/overlays': the folder '/sys/overlays' cannot be created in '/sys'.*exit=1"
  ${_scans}/scan_a.png --sample-mass 1 --csv ${_out}/ok.csv --overlay /sys/overlays)
foreach(_t "an output that is a folder" "an output under a file" "an output in an unwritable folder"
           "an overlay folder that cannot be created")
  set_tests_properties("fragscan: ${_t} is refused before the analysis" PROPERTIES
    FAIL_REGULAR_EXPRESSION "\\[1/1\\]")
endforeach()
add_test(NAME "fragscan-synth: an output that is a folder is refused before the scan is drawn"
  COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:fragscan-synth> ${_scans}.png --truth ${_scans})
set_tests_properties("fragscan-synth: an output that is a folder is refused before the scan is drawn"
  PROPERTIES PASS_REGULAR_EXPRESSION "fragscan-synth --truth: cannot write '[^']*scans': it is a folder.*exit=1"
  FAIL_REGULAR_EXPRESSION "true components")
