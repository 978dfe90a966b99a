# Gaussian mixture models of fixed dimension: the model (log-density by log-sum-exp) and an EM
# trainer (k-means++ seeding, restarts, regularisation, BIC) with storage sized at construction.
sextant_core_library(gmm DEPS sextant::gaussian)
