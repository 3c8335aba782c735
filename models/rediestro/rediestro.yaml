# REDIESTRO stand-in: all robot data (read by rediestro.dh_robot.load_dh_robot,
# tools/rediestro/dh_robot.py).
#
# Written by `python3 -m rediestro.search_isotropic_design --write`; after editing,
# run `python3 -m rediestro.generate_model` (both with PYTHONPATH=tools, from the
# repository root) to regenerate rediestro.sdf (the tests check it).
# Where each number came from is marked SOURCE: search | formula | estimate.
#
# Units: SI (m, rad, kg, s); degrees only in comments.
# Frames: B = base = DH frame 0 = link0's frame (the scene welds it to the world W at
# the origin, z up, so B = W); Di = DH frame i; F = flange = DH frame 7; P = tool
# centre point, fixed in F at isotropy.p_FP.
name: rediestro

# Standard (distal) Denavit-Hartenberg table, joint 1 first:
#   X_D(i-1)Di = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),
#   theta_i = q_i + theta_offset_i.
# Joint i turns about z of D(i-1), through D(i-1)'s origin. a_i >= 0 is the common
# normal of axes i and i+1 (along x_i), d_i the offset along z(i-1), alpha_i the twist
# from z(i-1) to z_i about x_i. a_7 = alpha_7 = 0: the flange F = D7 lies on joint 7's
# axis with z_F along it, d_7 from D6 to the flange face.
# SOURCE: search (tools/rediestro/search_isotropic_design.py) for a, d, alpha;
# lengths to 1 um, angles to 1 urad. A STAND-IN: REDIESTRO's real table (Shah,
# M.E.Sc. thesis, UWO 2004) is not public. theta_offset = the joint angles at the
# table-contact posture, so q = 0 there (limits centred on the task, q2 = 0 the
# posture task's home); theta_offset_1 puts the contact point on +x_W,
# theta_offset_7 puts x_F on +x_W.
dh_table:
  - {a: 0.121255, d: 0.150000, alpha: 0.988545, theta_offset: 1.478503}  # 1: alpha   56.639 deg, offset   84.712 deg
  - {a: 0.018820, d: -0.049856, alpha: -0.998659, theta_offset: -1.120706}  # 2: alpha  -57.219 deg, offset  -64.212 deg
  - {a: 0.219205, d: 0.343508, alpha: 1.614015, theta_offset: -0.582094}  # 3: alpha   92.476 deg, offset  -33.352 deg
  - {a: 0.072624, d: 0.165249, alpha: -1.591136, theta_offset: -1.454093}  # 4: alpha  -91.165 deg, offset  -83.313 deg
  - {a: 0.312535, d: -0.021017, alpha: 0.257054, theta_offset: -0.632637}  # 5: alpha   14.728 deg, offset  -36.247 deg
  - {a: 0.091580, d: -0.006615, alpha: 1.391333, theta_offset: 2.942024}  # 6: alpha   79.718 deg, offset  168.566 deg
  - {a: 0.000000, d: 0.060000, alpha: 0.000000, theta_offset: 1.637407}  # 7: alpha    0.000 deg, offset   93.817 deg

# Joint data (in q). SOURCE: estimate, after the KUKA LBR iiwa 7 R800 data sheet:
#   position limits +-170/120/170/120/170/120/175 deg,
#   velocity limits 98/98/100/130/140/180/180 deg/s,
#   effort limits 176/176/110/110/110/40/40 N m;
#   damping 0.5 N m s/rad for every joint (estimate, small).
# Actuators (SOURCE: estimate, typical of harmonic-drive research arms): frameless motor
# rotor inertias 2.0e-5 (joints 1-2), 1.2e-5 (3-4), 6e-6 (5), 4e-6 (6-7) kg m^2 behind
# 160:1 (joints 1-5) and 120:1 (6-7) reducers, i.e. reflected inertias G^2 J_rotor of
# 0.51, 0.51, 0.31, 0.31, 0.15, 0.058, 0.058 kg m^2. Without them the wrist (link7 and
# the tool: 3e-3 kg m^2 about joint 7) would be unrealistically light, and no 1 kHz
# controller with the paper's gains could be stable on it.
joints:
  - {position_lower: -2.967060, position_upper: 2.967060, velocity_limit: 1.7104, effort_limit: 176.0, damping: 0.5, rotor_inertia: 2.0e-05, gear_ratio: 160}  # joint 1
  - {position_lower: -2.094395, position_upper: 2.094395, velocity_limit: 1.7104, effort_limit: 176.0, damping: 0.5, rotor_inertia: 2.0e-05, gear_ratio: 160}  # joint 2
  - {position_lower: -2.967060, position_upper: 2.967060, velocity_limit: 1.7453, effort_limit: 110.0, damping: 0.5, rotor_inertia: 1.2e-05, gear_ratio: 160}  # joint 3
  - {position_lower: -2.094395, position_upper: 2.094395, velocity_limit: 2.2689, effort_limit: 110.0, damping: 0.5, rotor_inertia: 1.2e-05, gear_ratio: 160}  # joint 4
  - {position_lower: -2.967060, position_upper: 2.967060, velocity_limit: 2.4435, effort_limit: 110.0, damping: 0.5, rotor_inertia: 6.0e-06, gear_ratio: 160}  # joint 5
  - {position_lower: -2.094395, position_upper: 2.094395, velocity_limit: 3.1416, effort_limit: 40.0, damping: 0.5, rotor_inertia: 4.0e-06, gear_ratio: 120}  # joint 6
  - {position_lower: -3.054326, position_upper: 3.054326, velocity_limit: 3.1416, effort_limit: 40.0, damping: 0.5, rotor_inertia: 4.0e-06, gear_ratio: 120}  # joint 7

# Mass properties of link0..link7, in each link's body frame L_i (L_i = D(i-1) turned
# by theta_i about z; L_0 = B). SOURCE: formula (estimate_link_inertials in the search
# script) on estimates: aluminium tubes of outer radius link_radius, wall 5 mm, x1.5
# for covers and cabling, along each link's DH polyline, plus the actuator of joint
# i+1 (motor, harmonic drive, brake: 3.0, 2.3, 2.3, 1.6, 1.1, 1.1 kg for joints 2..7)
# as a solid cylinder at D_i's origin; link7 carries a 0.3 kg flange plate; link0 (the welded
# base) is 4.0 kg. Total 26.60 kg, of which moving links 1..7 22.60 kg.
# p_LLcm: centre of mass in L (m); I_LLcm: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the
# centre of mass, expressed in L (kg m^2).
links:
  - mass: 4.0000  # link0
    p_LLcm: [0.000000, 0.000000, 0.086000]
    I_LLcm: [0.0196623, 0.0196623, 0.0196020, 0.0000000, 0.0000000, 0.0000000]
  - mass: 4.8119  # link1
    p_LLcm: [0.085801, 0.000000, 0.134383]
    I_LLcm: [0.0165874, 0.0266656, 0.0225332, 0.0000000, -0.0064478, 0.0009587]
  - mass: 2.7587  # link2
    p_LLcm: [0.016119, 0.000000, -0.046847]
    I_LLcm: [0.0061372, 0.0049451, 0.0058162, 0.0000000, 0.0001338, -0.0007284]
  - mass: 6.0588  # link3
    p_LLcm: [0.109701, 0.000000, 0.278462]
    I_LLcm: [0.0769100, 0.1343466, 0.0744936, 0.0000000, -0.0432332, -0.0000691]
  - mass: 3.1889  # link4
    p_LLcm: [0.041962, 0.000000, 0.136649]
    I_LLcm: [0.0138371, 0.0157309, 0.0109287, 0.0000000, -0.0038271, 0.0000226]
  - mass: 3.3281  # link5
    p_LLcm: [0.201325, 0.000000, -0.020574]
    I_LLcm: [0.0084102, 0.0460035, 0.0455110, 0.0000000, 0.0002970, 0.0001882]
  - mass: 1.7559  # link6
    p_LLcm: [0.073323, 0.000000, -0.006532]
    I_LLcm: [0.0041807, 0.0040903, 0.0048672, 0.0000000, 0.0000107, 0.0001344]
  - mass: 0.7008  # link7
    p_LLcm: [0.000000, 0.000000, 0.042843]
    I_LLcm: [0.0009770, 0.0009770, 0.0013976, 0.0000000, 0.0000000, 0.0000000]

# Radius of the visual tubes (m). SOURCE: estimate (a ~1 m arm, ~7 kg payload).
link_radius: 0.055

# Named postures q (rad).
#   isotropic: kappa([J_omega; J_v/L]) = 1 here; q1 = q7 = 0 (they do not change it).
#     SOURCE: search.
#   table_contact: P at the contact point (centre of the slide line) on the table top,
#     pad down, q2 = 0; q = 0 up to the 1 urad rounding of theta_offset. SOURCE: Newton.
#   cleaning_start: P 0.45 m above the contact point, pad down (R_WF = RotX(pi)),
#     q2 = 0. SOURCE: Newton continuation from table_contact (1e-12 rad).
postures:
  isotropic: [0.0, 0.39446713, -1.696796013, -0.41537529, 2.277241144, 1.495817389, 0.0]
  table_contact: [3.28677e-07, 0.0, 4.184e-09, -2.74519e-07, -2.90959e-07, 2.79856e-07, -2.00434e-07]
  cleaning_start: [-0.481565886353, 0.0, -0.480193966255, -0.305116068742, -1.281435687097, 1.386055213283, -0.746863407347]

# Isotropy of J_h = [J_omega; J_v / L] (6x7) at P. SOURCE: search; condition_number
# is recomputed from this file by tests/test_rediestro_model.py.
isotropy:
  posture: isotropic
  characteristic_length: 0.144555  # L (m), found with the design.
  p_FP: [0.0, 0.0, 0.08]  # P: 0.03 m wrist F/T sensor + 0.05 m eraser pad, along +z_F.
  condition_number: 1.000006

# The cleaning task the design suits (W = B). SOURCE: chosen with the design (search);
# numbers rounded to the cm. Contact point = p_WP_start - descent_length * z_W.
# Along the path (Newton from cleaning_start in 1 mm steps, q2 = 0, R_WF constant):
#   kappa([J_v/L; J_omega; e2^T]) 6.42..8.47; sigma_min of [J_v; J_omega; e2^T] (SI) >= 0.096;
#   joint-limit margin >= 40.6 deg.
task_geometry:
  table_top_height: 0.070  # m above the base frame.
  start_posture: cleaning_start
  p_WP_start: [0.300, 0.000, 0.520]  # 0.45 m above the contact point.
  rpy_WF: [3.141592653589793, 0.0, 0.0]  # R_WF = RotX(pi): pad down, x_F = x_W.
  descent_length: 0.45
  slide_direction_W: [0.000000000, 1.000000000, 0.000000000]
  slide_half_length: 0.15  # P slides +-0.15 m about the contact point.
