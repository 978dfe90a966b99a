# Gaussian models: 1D and fixed-dimension multivariate MLE, log-pdf through Cholesky,
# Mahalanobis distance, log-sum-exp. Header-only (templates on the dimension).
sextant_core_library(gaussian)
