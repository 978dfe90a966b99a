# Kalman filtering: fixed-size filter template (Joseph update, NIS gating), constant-velocity
# model, ball track lifecycle, RTS smoother, chi-square quantiles. Header-only (templates).
sextant_core_library(kalman)
