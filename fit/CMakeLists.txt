# fragkit::fit: the estimators (power-law fits, alternatives, bootstrap, xmin scans); depends on core.
find_package(GSL REQUIRED)
find_package(Threads REQUIRED)
add_library(fragkit_fit
  src/sample.cpp
  src/numeric.cpp
  src/continuous.cpp
  src/discrete.cpp
  src/xmin_scan.cpp
  src/alternatives.cpp
  src/draw.cpp
  src/generate.cpp
  src/bootstrap.cpp
  src/binned.cpp
  src/pipeline.cpp
  src/model_choice.cpp
  src/xmin_stability.cpp
  src/plot.cpp
  src/commands.cpp)
add_library(fragkit::fit ALIAS fragkit_fit)
target_include_directories(fragkit_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fragkit_fit PUBLIC fragkit::core PRIVATE GSL::gsl fmt::fmt Threads::Threads)

add_executable(fragfit app/fragfit.cpp)
target_link_libraries(fragfit PRIVATE fragkit::fit fragkit::core fragkit::cli fmt::fmt GSL::gsl)
