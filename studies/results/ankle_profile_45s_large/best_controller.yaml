# time_profile parameters of the best candidate of 'ankle_profile_45s_large': a ROS parameter file (--ros-args --params-file, geyer-sim simulate --controller-params)
/**:
  ros__parameters:
    joint: ankle_plantarflexion
    peak_torque_nm_per_kg: 0.1444733657808334
    body_mass_kg: 80.0
    peak_time_fraction: 0.5150536740023072
    rise_time_fraction: 0.20313630884848338
    fall_time_fraction: 0.2352323717588044
    n_strides: 3
    heel_strike_detector: sim
    torque_limit_nm: 200.0
    phase_estimator: heel_strike
    portrait_window_s: 2.0
    portrait_phase_offset: 0.0496
