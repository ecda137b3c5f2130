# OpenCV reads the PNGs in tum_rgbd_reader.cpp only; the public header uses core types.
omnimapper_add_plugin(tum_rgbd SOURCES tum_rgbd_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)
