# radar/landmark_array (radar_slam/RadarLandmarkArray): every reported landmark (observations >= min_observations).
Header header
RadarLandmark[] landmarks
