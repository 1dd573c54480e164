# fragfit benchmark: bench_fit scaling | precision | export (see bench_fit.cpp and fit_peers.sh)
add_executable(bench_fit ${CMAKE_CURRENT_LIST_DIR}/bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE fragkit::fit fmt::fmt)
