# One corner-reflector landmark of radar_landmarks (see README, radar_landmarks).
uint32 id                   # stable for the node's lifetime
geometry_msgs/Point position  # m, in the header's frame (z = 0)
float64[4] covariance       # m^2, row-major 2x2 of (x, y): the spread of its clusters' centroids, floored at (0.02 m)^2
float32 rcs                 # dBsm, mean RCS of its points
uint32 observations         # accepted clusters that made it
uint32 points               # DDAF points of those clusters
time first_seen
time last_seen
