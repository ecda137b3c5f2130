# Redwood / ICL-NUIM reader: scans the folder and reads the trajectory; the
# frames are served by seven_scenes' RgbdImageFolderReader (OpenCV stays there).
omnimapper_add_plugin(redwood SOURCES redwood_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::plugin_seven_scenes
  PRIVATE_DEPS omnimapper::io)
