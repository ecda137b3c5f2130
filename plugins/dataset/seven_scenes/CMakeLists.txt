# 7-Scenes reader and the image-folder RGB-D reader it shares with "redwood".
# OpenCV decodes the images in rgbd_image_folder.cpp only; the headers use core types.
omnimapper_add_plugin(seven_scenes SOURCES rgbd_image_folder.cpp seven_scenes_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)
