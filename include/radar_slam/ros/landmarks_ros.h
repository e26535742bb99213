// ROS glue of the corner-reflector landmarks: ddaf/points (PointCloud2 with
// x y z rcs, read through PCL as PclBeamPoint) in, the landmarks out on
// radar/landmarks (visualization_msgs/MarkerArray: a sphere, a covariance
// ellipse and a label each) and radar/landmark_array (radar_slam/RadarLandmarkArray:
// positions with covariance), in the points' frame or, with ~fixed_frame
// (e.g. SLAM's map), in that frame: each cloud waits in a tf2 message filter
// until its transform at the cloud's stamp is known, and is counted when tf
// drops it; counts on /diagnostics.
// Used by the node radar_landmarks and its nodelet.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <message_filters/subscriber.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <mutex>

#include "radar_slam/RadarLandmarkArray.h"
#include "radar_slam/geometry.h"
#include "radar_slam/landmarks/landmark_detector.h"
#include "radar_slam/param_doc.h"

namespace radar_slam {

struct LandmarksRosOptions {
  LandmarkOptions landmarks;  // every key of LandmarkOptions::table(), as ~KEY
  double marker_scale = 0.4;  // m, sphere diameter in rviz
  std::string fixed_frame;    // cluster in this frame (tf at each cloud's stamp); "": the cloud's own
  int tf_queue = 50;          // clouds that may wait for their transform
  std::string trajectory_topic;  // nav_msgs/Path of base_link in map (SLAM's robot_trajectory): each landmark
                                 // observation placed again by it; "": off
  std::string base_frame = "base_link";  // the Path's and tf's vehicle frame (and the sight gate's viewpoint)

  static const OptionTable<LandmarksRosOptions>& table();
  static LandmarksRosOptions fromParams(const ros::NodeHandle& pnh);  // throws OptionError by name
  static std::vector<ParamDoc> docs() { return table().docs(); }
};

namespace ros_conv {
radar_slam::RadarLandmarkArray toLandmarkArray(const std::vector<Landmark>& lms, const std_msgs::Header& header);
// The cloud's points (x, y, rcs) moved by `t` (the cloud's frame into the fixed frame): the full 3-D
// transform, of which x and y are kept.
std::vector<LandmarkInput> transformInputs(const std::vector<LandmarkInput>& in, const std::vector<float>& z,
                                           const geometry_msgs::Transform& t);
visualization_msgs::MarkerArray toLandmarkMarkers(const std::vector<Landmark>& lms, const std_msgs::Header& header,
                                                  double scale);
}  // namespace ros_conv

class LandmarksRos {
 public:
  LandmarksRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void onPath(const nav_msgs::Path::ConstPtr& msg);
  void publish(const std_msgs::Header& cloud_header);  // the landmarks, placed by the trajectory when there is one
  bool place(Time t, double& x, double& y);           // odom at t -> the trajectory's frame
  void onTfDropped(const sensor_msgs::PointCloud2::ConstPtr& msg, tf2_ros::filter_failure_reasons::FilterFailureReason r);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);

  LandmarksRosOptions options_;
  std::unique_ptr<LandmarkDetector> det_;
  ros::Subscriber sub_;                                 // without ~fixed_frame
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;          // with it ...
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  message_filters::Subscriber<sensor_msgs::PointCloud2> filtered_sub_;
  std::unique_ptr<tf2_ros::MessageFilter<sensor_msgs::PointCloud2>> tf_filter_;
  ros::Subscriber path_sub_;
  PoseHistory odom_poses_{1e12};  // base_link in the clouds' frame at each cloud's stamp (~trajectory_topic)
  PoseHistory traj_poses_{1e12};  // base_link in the trajectory's frame, the last Path
  std::string traj_frame_;
  uint64_t paths_ = 0, bad_paths_ = 0, unplaced_ = 0;
  size_t published_ = 0;  // landmarks in the last radar/landmark_array (placed by the trajectory, if any)
  ros::Publisher markers_pub_, array_pub_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  uint64_t received_ = 0, bad_clouds_ = 0, frame_changes_ = 0, time_resets_ = 0;
  uint64_t tf_dropped_ = 0, tf_failed_ = 0, out_of_order_ = 0;
  uint64_t no_viewpoint_ = 0;  // sight gate on: clouds without a base_frame position (their sight not judged)
  static constexpr double kViewpointAge = 0.2;  // s: the newest base_frame tf may be this far from a cloud's stamp
  std::optional<Point2D> sightViewpoint(const std::string& frame, const ros::Time& stamp);
  // s: with ~fixed_frame, a cloud at most this much older than the last is one the tf filter let go late
  // (used, counted); further back is a time reset (a looping replay)
  static constexpr double kTfReorderTolerance = 1.0;  // clouds tf dropped (no transform in time / queue full), lookups failed
  ros::Time last_stamp_;  // of the last cloud used
  std::string frame_, last_problem_;
};

}  // namespace radar_slam
