# Best candidate of optimisation 'speed_1.35_seed2' (geyer-sim optimize): total 3.87805, generation 99
# mean_speed_mps 1.4, cost_of_transport 3.835, speed 0, joint_limit_torque 4.339, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.2503631950295766
  gain_ta_length: 1.0190539520623516
  gain_sol_ta: 0.3931423107765246
  gain_gas: 1.1301042296942199
  gain_vas: 1.1859831888464845
  trunk_gain_p: 1.95854860193487
  trunk_gain_d: 0.17879799405872304
  trunk_reference_lean_deg: 5.890844619454644
  gain_ham_swing: 0.6740779993113264
  gain_glu_swing: 0.4946889183592895
  gain_hfl_length: 0.47187644926119754
  gain_ham_hfl_length: 3.8706017615962924
  gain_lean: 1.2182980570601378
