# Best candidate of optimisation 'speed_1.35' (geyer-sim optimize): total 3.87997, generation 92
# mean_speed_mps 1.4, cost_of_transport 3.834, speed 0, joint_limit_torque 4.597, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.2328381705588254
  gain_ta_length: 1.2119915571187754
  gain_sol_ta: 0.40559024866126137
  gain_gas: 1.1179789222680523
  gain_vas: 1.162863225741563
  trunk_gain_p: 1.9197328973795869
  trunk_gain_d: 0.18843965188791084
  trunk_reference_lean_deg: 5.9876392144009785
  gain_ham_swing: 0.6588888399167881
  gain_glu_swing: 0.48182305659817515
  gain_hfl_length: 0.4583671406313814
  gain_ham_hfl_length: 4.189700829443435
  gain_lean: 1.1323463931149393
