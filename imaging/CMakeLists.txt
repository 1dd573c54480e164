# fragkit::imaging and fragscan.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

add_library(fragkit_imaging
  src/batch.cpp
  src/image_io.cpp
  src/moments.cpp
  src/overlay.cpp
  src/run_labeller.cpp
  src/scan_analysis.cpp
  src/shape_check.cpp
  src/split.cpp
  src/synthetic_scan.cpp
  src/threshold.cpp)
add_library(fragkit::imaging ALIAS fragkit_imaging)
target_include_directories(fragkit_imaging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${OpenCV_INCLUDE_DIRS})
# OpenCV stays out of the public headers, so it is linked PRIVATE.
target_link_libraries(fragkit_imaging PUBLIC fragkit::core
                                      PRIVATE ${OpenCV_LIBS} fmt::fmt Threads::Threads)

# fragscan: scans -> fragment table, overlays, shape check.
add_executable(fragscan app/fragscan.cpp)
target_link_libraries(fragscan PRIVATE fragkit::imaging fragkit::core fragkit::cli fmt::fmt)

# fragscan-synth: synthetic scans with ground truth (data-samples/scans, tests, benchmarks).
add_executable(fragscan-synth app/fragscan_synth.cpp)
target_link_libraries(fragscan-synth PRIVATE fragkit::imaging fragkit::cli fmt::fmt)
