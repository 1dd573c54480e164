# Simulation tests (this folder is only added with FRAGKIT_WITH_SIM): engine, sample side
# and program, impact series.
include(engine.cmake)
include(sample.cmake)
include(render.cmake)
