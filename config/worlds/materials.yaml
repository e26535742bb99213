# Materials of the simulated worlds: how a surface scatters 77 GHz radar back
# and how much a bounce off it loses. Every material needs every field.
#
#   rcs_mean_dbsm       mean RCS of one scattering centre at normal incidence
#   rcs_sigma_db        spread of the centres' mean RCS (log-normal, fixed per centre)
#   angle_exponent      n in RCS(theta) = mean + 10 n log10(cos theta): rough
#                       surfaces scatter widely (small n), smooth ones mostly
#                       back along the normal (large n)
#   scatterer_spacing   m between scattering centres along the surface
#   corner_rcs_dbsm     RCS of a polygon corner (car corners, column edges), ~ for none
#   specular_rcs_dbsm   glint of a flat surface seen along its normal; it is also
#                       the source of the vehicle-wall multi-bounce ghosts at
#                       2R, 3R (~ for none)
#   reflection_loss_db  loss per bounce off the surface (multipath, mirror images);
#                       surfaces below sensors.yaml radar.mirror_max_loss_db
#                       produce mirror images of cars, columns and reflectors
#
# Per-detection RCS then spreads further by Swerling-1 fading (about 5.6 dB).
# The thesis's figures: cars about 10 +- 5 dBsm, concrete -10 to +5 dBsm.
materials:
  concrete:
    rcs_mean_dbsm: -4.0
    rcs_sigma_db: 3.0
    angle_exponent: 1.5
    scatterer_spacing: 0.35
    corner_rcs_dbsm: 2.0
    specular_rcs_dbsm: 6.0
    reflection_loss_db: 8.0
  corrugated_metal:      # square-wave sheet metal: its edges act as dihedrals
    rcs_mean_dbsm: 0.0
    rcs_sigma_db: 4.0
    angle_exponent: 0.5
    scatterer_spacing: 0.25   # overridden by the wall's profile (half its period)
    corner_rcs_dbsm: ~
    specular_rcs_dbsm: 28.0
    reflection_loss_db: 2.5
  sheet_metal:           # the flat garage door: a mirror
    rcs_mean_dbsm: -12.0
    rcs_sigma_db: 3.0
    angle_exponent: 4.0
    scatterer_spacing: 0.4
    corner_rcs_dbsm: ~
    specular_rcs_dbsm: 32.0
    reflection_loss_db: 0.5
  car:
    rcs_mean_dbsm: 5.0
    rcs_sigma_db: 4.0
    angle_exponent: 0.7
    scatterer_spacing: 0.5
    corner_rcs_dbsm: 12.0
    specular_rcs_dbsm: ~
    reflection_loss_db: 6.0   # curved, painted: a poor mirror
  steel_pole:
    rcs_mean_dbsm: 5.0
    rcs_sigma_db: 3.0
    angle_exponent: 0.0
    scatterer_spacing: 0.3
    corner_rcs_dbsm: 8.0
    specular_rcs_dbsm: ~
    reflection_loss_db: 6.0   # small and round: no useful mirror
  snow:                  # snow banks: many weak, wide scatterers
    rcs_mean_dbsm: -10.0
    rcs_sigma_db: 5.0
    angle_exponent: 0.3
    scatterer_spacing: 0.25
    corner_rcs_dbsm: ~
    specular_rcs_dbsm: ~
    reflection_loss_db: 15.0
  reflector_metal:       # corner reflectors: their RCS comes from the edge length
    rcs_mean_dbsm: 0.0
    rcs_sigma_db: 0.0
    angle_exponent: 0.0
    scatterer_spacing: 1.0
    corner_rcs_dbsm: ~
    specular_rcs_dbsm: ~
    reflection_loss_db: 10.0  # too small to act as a mirror
  pedestrian:            # a walking person: about -5 dBsm at 77 GHz, scattering every way
    rcs_mean_dbsm: -5.0
    rcs_sigma_db: 3.0
    angle_exponent: 0.0
    scatterer_spacing: 0.3
    corner_rcs_dbsm: ~
    specular_rcs_dbsm: ~
    reflection_loss_db: 15.0
