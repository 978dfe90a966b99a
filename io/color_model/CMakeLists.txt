# Colour model text files (ball_detector::ColorModel) and the course's pixel CSVs: written by
# sextant-train-color, read by the tracker daemon and the render tool.
sextant_io_library(color_model SOURCES src/color_model_file.cpp
  DEPS sextant::ball_detector opencv_core)
