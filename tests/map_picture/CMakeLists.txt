# Map pictures: scale bar length, annotation placement, the cropped trajectory picture.
sextant_test(test_map_picture
  SOURCES test_map_picture.cpp
  DEPS sextant::map_picture sextant::trajectory_eval opencv_imgcodecs
  TIMEOUT 60)
