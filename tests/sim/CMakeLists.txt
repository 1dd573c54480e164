include(engine.cmake OPTIONAL)
include(sample.cmake OPTIONAL)
