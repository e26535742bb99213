# All detections of one radar unit's measurement cycle, in its sensor frame.
# header.stamp is the unit's measurement time, header.frame_id its frame
# (radar_fl, radar_fr, radar_rl, radar_rr).
std_msgs/Header header
uint8 unit                  # unit index (0 FL, 1 FR, 2 RL, 3 RR)
uint16 meas_counter         # the radar's measurement cycle counter
uint16 announced            # detections the status frame announced
bool short_cycle            # closed before all announced detections arrived
RadarDetection[] detections
