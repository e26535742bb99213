# One decoded radar detection (an ARS408 "cluster"), in the unit's own sensor
# frame (REP-103: x along the boresight, y to the sensor's left).

uint8 UNIT_FL=0
uint8 UNIT_FR=1
uint8 UNIT_RL=2
uint8 UNIT_RR=3

uint8 unit              # which radar (index of config/tuktuk.yaml units)
uint16 id               # detection id within the measurement cycle
time stamp              # measurement time (status frame receive time - latency)

float32 x               # m, sensor frame
float32 y               # m, sensor frame, positive left
float32 range           # m
float32 azimuth         # rad, counter-clockwise from the boresight
float32 range_rate      # m/s, Doppler radial velocity, positive receding
float32 vx              # m/s, relative velocity along x (0 if the protocol is radial only)
float32 vy              # m/s, relative velocity along y
float32 rcs             # dBsm
int8 dyn_prop           # dynamic property code, -1 if not sent

# Quality (Cluster_2_Quality). has_quality is false when no quality frame came;
# the fields then hold -1.
bool has_quality
int8 dist_long_rms      # raw rms code (DBC), -1 if absent
int8 dist_lat_rms
int8 vrel_long_rms
int8 vrel_lat_rms
int8 pdh0               # false-alarm probability code
int8 ambig_state        # Doppler ambiguity state code
int8 invalid_state      # validity state code
