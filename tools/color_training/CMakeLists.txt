# Colour model training: labelled-pixel loaders (shared with the render tool and the tests) and
# the sextant-train-color command. The model file format itself is io/color_model.
add_library(sextant_color_training STATIC src/labelled_pixels.cpp)
target_include_directories(sextant_color_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_color_training PUBLIC sextant::io_color_model sextant::ball_detector
  opencv_core opencv_imgcodecs)
sextant_target_warnings(sextant_color_training)
add_library(sextant::color_training ALIAS sextant_color_training)

add_executable(sextant-train-color src/train_color_main.cpp)
target_link_libraries(sextant-train-color PRIVATE sextant::io_params sextant::color_training)
sextant_target_warnings(sextant-train-color)
