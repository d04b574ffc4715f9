# Reading and writing what the studio records: camera images, calibration,
# (later) demonstration datasets.
add_library(pacstudio_datasets image_io.cpp video_io.cpp hdf5_dataset.cpp recording.cpp)
add_library(pacstudio::datasets ALIAS pacstudio_datasets)
pacstudio_library_headers(pacstudio_datasets)
target_link_libraries(pacstudio_datasets
  PUBLIC pacstudio::core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json PkgConfig::HDF5)
pacstudio_target_warnings(pacstudio_datasets)
