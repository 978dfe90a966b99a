# Localizer benchmark; the MRPT peer (CMonteCarloLocalization2D on the same map, scans and
# particle counts) only with -DSEXTANT_WITH_MRPT=ON.
sextant_benchmark(bench_localizer
  SOURCES bench_localizer.cpp
  DEPS sextant::particle_filter sextant::trajectory_eval)
if(TARGET bench_localizer AND SEXTANT_WITH_MRPT)
  target_link_libraries(bench_localizer PRIVATE sextant::trajectory_eval_mrpt)
  target_compile_definitions(bench_localizer PRIVATE SEXTANT_WITH_MRPT=1)
endif()
