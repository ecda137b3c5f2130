# plane_landmarks, plane_relations and the landmarks output. PCL (segmentation,
# features) is used by plane_extraction.cpp only; the public headers need Eigen
# and core types. The top-level find_package(PCL) asks for common and io only,
# so the components are added here (VTK not searched, PCL's status lines hidden
# like at the top level).
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
set(_planes_log_level "${CMAKE_MESSAGE_LOG_LEVEL}")
if(NOT CMAKE_MESSAGE_LOG_LEVEL OR CMAKE_MESSAGE_LOG_LEVEL MATCHES "^(NOTICE|STATUS)$")
  set(CMAKE_MESSAGE_LOG_LEVEL WARNING)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common features search sample_consensus segmentation)
set(CMAKE_MESSAGE_LOG_LEVEL "${_planes_log_level}")
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)

omnimapper_add_plugin(plane_landmarks
  SOURCES plane_fit.cpp plane_extraction.cpp plane_landmarks.cpp plane_relations.cpp
          landmarks_output.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS omnimapper::io pcl_common pcl_features pcl_search pcl_sample_consensus
               pcl_segmentation)
