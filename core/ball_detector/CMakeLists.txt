# Colour-blob ball detector: colour-space conversion, a lookup table over the quantised RGB cube
# built from a GMM colour model, threshold, binary morphology, connected components.
sextant_core_library(ball_detector
  SOURCES src/color_lut.cpp src/binary_morphology.cpp src/blob_extractor.cpp src/ball_detector.cpp
  src/color_training.cpp
  DEPS sextant::gmm)
