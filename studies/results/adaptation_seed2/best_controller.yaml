# time_profile parameters of the best candidate of 'adaptation_seed2': a ROS parameter file (--ros-args --params-file, geyer-sim simulate --controller-params)
/**:
  ros__parameters:
    joint: ankle_plantarflexion
    peak_torque_nm_per_kg: 0.16966401617065185
    body_mass_kg: 80.0
    peak_time_fraction: 0.5151682863467492
    rise_time_fraction: 0.1966589746968488
    fall_time_fraction: 0.11331324008624777
    n_strides: 3
    heel_strike_detector: sim
    torque_limit_nm: 200.0
    phase_estimator: heel_strike
    portrait_window_s: 2.0
    portrait_phase_offset: 0.0496
