quadtrack_add_library(target
  SOURCES ctrv_model.cpp target_ekf.cpp target_predictor.cpp
          tag_detector.cpp tag_pose.cpp tag_measurement.cpp
  DEPS quadtrack::common opencv_core opencv_imgproc opencv_calib3d apriltag::apriltag fmt::fmt)
