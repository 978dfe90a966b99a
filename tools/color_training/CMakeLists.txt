# Colour model training: the model file format + labelled-pixel loaders (library shared with the
# render tool and the tracker daemon) and the sextant-train-color command.
add_library(sextant_color_model_file STATIC src/color_model_file.cpp src/labelled_pixels.cpp)
target_include_directories(sextant_color_model_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_color_model_file PUBLIC sextant::ball_detector opencv_core opencv_imgcodecs)
sextant_target_warnings(sextant_color_model_file)
add_library(sextant::color_model_file ALIAS sextant_color_model_file)

add_executable(sextant-train-color src/train_color_main.cpp)
target_link_libraries(sextant-train-color PRIVATE sextant::color_model_file)
sextant_target_warnings(sextant-train-color)
