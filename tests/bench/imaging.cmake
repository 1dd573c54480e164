# Imaging benchmarks. Built, never run by ctest; see the README "Benchmarks".
#   bench_imaging             Google Benchmark: 7000 x 5000 scan, decode + analysis per format
#   bench_imaging_peer        fragkit vs scikit-image label + regionprops on the same file, ratio
#   bench_imaging_resolution  error against run time: area, mass, exponent drift when downsampling
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(bench_imaging bench_imaging.cpp bench_imaging_common.cpp)
target_link_libraries(bench_imaging PRIVATE fragkit::imaging benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(bench_imaging PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(bench_imaging PRIVATE FRAGKIT_BENCH_TMP="${PROJECT_BINARY_DIR}/bench-tmp")

add_executable(bench_imaging_peer bench_imaging_peer.cpp bench_imaging_common.cpp)
target_link_libraries(bench_imaging_peer PRIVATE fragkit::imaging fmt::fmt)
target_compile_definitions(bench_imaging_peer PRIVATE
  FRAGKIT_BENCH_TMP="${PROJECT_BINARY_DIR}/bench-tmp"
  FRAGKIT_SKIMAGE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench_imaging_skimage.py")

add_executable(bench_imaging_resolution bench_imaging_resolution.cpp)
target_link_libraries(bench_imaging_resolution PRIVATE fragkit::imaging fmt::fmt ${OpenCV_LIBS})
target_include_directories(bench_imaging_resolution PRIVATE ${OpenCV_INCLUDE_DIRS})
