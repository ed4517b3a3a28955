# Franka Emika Panda: limits, friction, gravity and the four bounding capsules used by dynzone.
# Every number's source is in docs/parameters.md. Units are in the key names.
robot: panda

gravity_mps2: [0.0, 0.0, -9.80665]

# Joint limits, joints 1..7 (franka_description joint_limits.yaml; Franka FCI docs,
# control-parameters-joint-panda.csv).
limits:
  q_min_rad:       [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
  q_max_rad:       [ 2.8973,  1.7628,  2.8973, -0.0698,  2.8973,  3.7525,  2.8973]
  qd_max_radps:    [ 2.1750,  2.1750,  2.1750,  2.1750,  2.6100,  2.6100,  2.6100]
  qdd_max_radps2:  [ 15.0,    7.5,     10.0,    12.5,    15.0,    20.0,    20.0]
  qddd_max_radps3: [ 7500.0,  3750.0,  5000.0,  6250.0,  7500.0,  10000.0, 10000.0]
  tau_max_Nm:      [ 87.0,    87.0,    87.0,    87.0,    12.0,    12.0,    12.0]

# Sigmoid friction, Gaz et al. 2019 Table I:
#   tau_f(qd) = phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3))
friction:
  phi1_Nm:    [5.4615e-01, 0.87224,    6.4068e-01,  1.2794,     8.3904e-01, 3.0301e-01,  5.6489e-01]
  phi2_sprad: [5.1181,     9.0657,     10.136,      5.5903,     8.3469,     17.133,      10.336]
  phi3_radps: [3.9533e-02, 2.5882e-02, -4.6070e-02, 3.6194e-02, 2.6226e-02, -2.1047e-02, 3.5526e-03]

# The paper's four robot capsules (end points in the frame of the named link, radius r_v).
# They enclose the real robot's self-collision capsules (franka_arm.xacro, [franka-description] in docs/references.md,
# geometric radii without the 0.03 m safety margin) and the Franka Hand with 5 mm to spare;
# the choice is explained in docs/parameters.md and checked by tests/robot/capsules_test.cpp.
capsules:
  - name: base_shoulder     # link0 column, link1, shoulder housing of link2
    link: panda_link1
    a_m: [0.0, 0.0, -0.333]
    b_m: [0.0, 0.0, 0.0]
    radius_m: 0.155
  - name: upper_arm         # link3 and the elbow housing of link4
    link: panda_link3
    a_m: [0.0, 0.0, -0.25]
    b_m: [0.0825, 0.0, 0.0]
    radius_m: 0.125
  - name: forearm           # link5 and the wrist housing of link6
    link: panda_link5
    a_m: [0.0, 0.0, -0.31]
    b_m: [0.0, 0.03, 0.0]
    radius_m: 0.095
  - name: wrist_hand        # link7, flange and Franka Hand
    link: panda_link7
    a_m: [0.0, 0.0, -0.06]
    b_m: [0.0, 0.0, 0.207]
    radius_m: 0.100
