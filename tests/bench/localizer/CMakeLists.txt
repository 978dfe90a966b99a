sextant_benchmark(bench_localizer
  SOURCES bench_localizer.cpp
  DEPS sextant::particle_filter sextant::trajectory_eval)
