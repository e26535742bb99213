// PoseLookup over tf2: where `child` (base_link) was in `parent` (odom) at a
// time, through any chain of frames tf knows. Never extrapolates: a time tf
// cannot interpolate fails.
#pragma once

#include <tf2/buffer_core.h>

#include <string>

#include "radar_slam/geometry.h"

namespace radar_slam {

class TfPoseLookup : public PoseLookup {
 public:
  TfPoseLookup(const tf2::BufferCore& tf, std::string parent, std::string child)
      : tf_(tf), parent_(std::move(parent)), child_(std::move(child)) {}

  bool at(Time t, Pose2D& out) const override;
  bool empty() const override;
  Time earliest() const override;
  Time latest() const override;
  const std::string& lastError() const { return error_; }

 private:
  const tf2::BufferCore& tf_;
  std::string parent_, child_;
  mutable std::string error_;
};

}  // namespace radar_slam
