// Precision and recall of reflector landmarks against true positions, free of
// ROS. Used by evaluate_landmarks and its tests.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/geometry.h"

namespace radar_slam {

struct DetectionScore {
  size_t detected = 0, truths = 0;
  size_t true_positives = 0;   // detections matched to a truth within the radius
  size_t truths_found = 0;     // truths with a match
  double precision = 0, recall = 0;  // true_positives / detected, truths_found / truths (0 when a count is 0)
  std::vector<double> errors;  // m, per matched truth: the distance to its match
};

// One-to-one matching, nearest pairs first: a second detection of the same
// truth is a false positive. Distances <= radius match.
DetectionScore scoreLandmarks(const std::vector<Point2D>& detected, const std::vector<Point2D>& truth, double radius);

// Per-point scoring of a threshold (the RCS threshold alone): every point
// within radius of some truth is a true positive (many-to-one), a truth is
// found when any point lies within radius of it.
DetectionScore scorePoints(const std::vector<Point2D>& points, const std::vector<Point2D>& truth, double radius);

// A mapped object of the world a false landmark can be told by (a car, a pole, a wall), in the frame of
// the landmarks.
struct NamedOutline {
  std::string name, kind;
  std::vector<Point2D> outline;  // a polyline, or a polygon when closed (one point: a point object)
  bool closed = false;
};

// m from p to the outline: to its nearest segment (or its one point); 0 inside a closed polygon.
// Infinity for an empty outline.
double distanceToOutline(const Point2D& p, const NamedOutline& o);

// The object nearest to p (index into objects, -1 when there are none) and its distance.
int nearestObject(const Point2D& p, const std::vector<NamedOutline>& objects, double* distance);

}  // namespace radar_slam
