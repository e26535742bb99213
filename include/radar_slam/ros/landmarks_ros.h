// ROS glue of the corner-reflector landmarks: ddaf/points (PointCloud2 with
// x y z rcs, read through PCL as PclBeamPoint) in, the landmarks out on
// radar/landmarks (visualization_msgs/MarkerArray: a sphere, a covariance
// ellipse and a label each) and radar/landmark_array (radar_slam/RadarLandmarkArray:
// positions with covariance), in the points' frame; counts on /diagnostics.
// Used by the node radar_landmarks and its nodelet.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <mutex>

#include "radar_slam/RadarLandmarkArray.h"
#include "radar_slam/landmarks/landmark_detector.h"
#include "radar_slam/param_doc.h"

namespace radar_slam {

struct LandmarksRosOptions {
  LandmarkOptions landmarks;  // every key of LandmarkOptions::table(), as ~KEY
  double marker_scale = 0.4;  // m, sphere diameter in rviz

  static const OptionTable<LandmarksRosOptions>& table();
  static LandmarksRosOptions fromParams(const ros::NodeHandle& pnh);  // throws OptionError by name
  static std::vector<ParamDoc> docs() { return table().docs(); }
};

namespace ros_conv {
radar_slam::RadarLandmarkArray toLandmarkArray(const std::vector<Landmark>& lms, const std_msgs::Header& header);
visualization_msgs::MarkerArray toLandmarkMarkers(const std::vector<Landmark>& lms, const std_msgs::Header& header,
                                                  double scale);
}  // namespace ros_conv

class LandmarksRos {
 public:
  LandmarksRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);

  LandmarksRosOptions options_;
  std::unique_ptr<LandmarkDetector> det_;
  ros::Subscriber sub_;
  ros::Publisher markers_pub_, array_pub_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  uint64_t received_ = 0, bad_clouds_ = 0, frame_changes_ = 0, time_resets_ = 0;
  ros::Time last_stamp_;  // of the last cloud used
  std::string frame_, last_problem_;
};

}  // namespace radar_slam
