# ROS params file of the walking node (defaults; units and meaning in nao_walking/params.py,
# the law behind each gain in docs/walking.md).
walking:
  ros__parameters:
    control_period: 0.01
    mode: zmp_preview
    stiffness: 1.0
    gait: {step_duration: 0.3, transfer_duration: 0.02, start_duration: 0.5, stop_duration: 0.5,
      swing_height: 0.012, travel_delay: 0.0, zmp_offset_x: 0.015, zmp_offset_inward: 0.0}
    limits: {max_forward: 0.1, max_backward: 0.06, min_width: 0.088, max_width: 0.2,
      max_turn_out: 0.7, max_turn_in: 0.15, max_step_height: 0.05, max_swing_height: 0.06,
      foot_clearance: 0.008}
    preview: {solver: lqr, horizon: 1.0, zmp_weight: 1.0, jerk_weight: 1.0e-06, constrain_zmp: false,
      zmp_margin: 0.015}
    posture: {keyframe: crouch, com_height: 0.0, torso_pitch: 0.0, lateral_lean: 0.0,
      max_lean: 0.15, arm_abduction: 0.0}
    feedforward: {enabled: true, dynamic_scale: 1.0, torque_margin: 0.9, velocity_feedback: 0.0}
    stabilizer:
      enabled: true
      ankle_gyro_gain: [0.05, 0.05]
      attitude_gain: [0.0, 0.0]
      attitude_damping: [0.0, 0.0]
      com_gain: 0.0
      relocate: true
      relocate_limit: 0.04
      touchdown_wait: 0.0
      touchdown_force: 5.0
      gyro_filter: 0.02
      max_correction: 0.15
    estimator: {velocity_filter: 0.03}
    fall: {max_tilt: 0.6, min_height: 0.2, fallen_stiffness: 0.2}
    velocity: {max_forward: 0.30, max_backward: 0.15, max_lateral: 0.15, max_turn: 1.0,
      steps_ahead: 3, timeout: 0.5, acceleration: [0.25, 0.25, 1.5]}
    cpg: {period: 0.7, lift: 0.1, push: 0.0, lateral: 0.12, max_swing: 0.12, ramp: 1.0}
    odom_frame: odom
    base_frame: base_link
    footprint_frame: base_footprint   # REP-120's, below base_link; "" leaves it out
    feedback_period: 0.1              # s between two action feedbacks
    # /odom covariance diagonals (x, y, z, roll, pitch, yaw): tune them to the robot
    pose_covariance_diagonal: [0.001, 0.001, 0.001, 0.001, 0.001, 0.03]
    twist_covariance_diagonal: [0.001, 0.001, 0.001, 0.001, 0.001, 0.03]
