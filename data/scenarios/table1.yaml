# The example task of the paper (Scalera et al. 2022, Table 1): the initial robot configuration
# q_d,0 and five way points q_d,1..5 [rad], joined by rest-to-rest quintics of t_wp = 2 s each.
# Source: doi 10.1007/s00170-022-09781-1, CC BY 4.0.
name: table1
t_wp_s: 2.0
# With our capsules the first segment takes the wrist-hand capsule 0.136 m below z = 0 of the base,
# so the paper's robot stood higher than its floor (docs/parameters.md, "Robot capsules"): a
# 0.15 m pedestal. Only the feasibility check uses it.
floor_z_m: -0.15
waypoints_rad:
  - [ 0.469, -0.619, -2.637, -2.721,  1.101,  3.440, -2.208]
  - [ 2.788,  1.602, -2.541, -2.080,  0.014,  0.817,  0.103]
  - [ 0.903, -0.713, -2.674, -1.387,  1.050,  3.167,  2.698]
  - [-0.945,  1.604, -2.531, -0.573, -0.272,  0.554,  1.219]
  - [ 1.372,  0.532, -1.414, -2.074,  0.161,  1.008, -0.846]
  - [-0.496, -1.288, -2.126, -1.390, -2.615,  2.759, -0.022]
