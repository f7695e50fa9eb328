# time_profile parameters of the best candidate of 'adaptation': a ROS parameter file (--ros-args --params-file, geyer-sim simulate --controller-params)
/**:
  ros__parameters:
    joint: ankle_plantarflexion
    peak_torque_nm_per_kg: 0.1725721758381513
    body_mass_kg: 80.0
    peak_time_fraction: 0.5338395056342751
    rise_time_fraction: 0.2373225209020323
    fall_time_fraction: 0.07599942424411496
    n_strides: 3
    heel_strike_detector: sim
    torque_limit_nm: 200.0
