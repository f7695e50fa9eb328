# Best candidate of optimisation 'adaptation' (geyer-sim optimize): total 3.80887, generation 3
# mean_speed_mps 1.395, cost_of_transport 3.76, speed 0, joint_limit_torque 4.876, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.193978267976496
  gain_ta_length: 1.067881763957981
  gain_sol_ta: 0.41142690644219215
  gain_gas: 1.06153648891392
  gain_vas: 1.1910679943227245
  trunk_gain_p: 1.880428761305347
  trunk_gain_d: 0.20634690878651193
  trunk_reference_lean_deg: 6.256390868622691
  gain_ham_swing: 0.6472177279911907
  gain_glu_swing: 0.5003236941976642
  gain_hfl_length: 0.5206037249545803
  gain_ham_hfl_length: 4.2003783791220926
  gain_lean: 1.1775681302652212
