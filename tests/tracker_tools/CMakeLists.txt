sextant_test(tracker_tools_test SOURCES test_color_model_file.cpp ../../tools/track_render/src/plane_fit.cpp
  DEPS sextant::color_training TIMEOUT 60)
target_include_directories(tracker_tools_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/track_render/src)
