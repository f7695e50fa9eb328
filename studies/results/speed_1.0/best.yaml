# Best candidate of optimisation 'speed_1.0' (geyer-sim optimize): total 3.9195, generation 99
# mean_speed_mps 1.047, cost_of_transport 3.827, speed 0, joint_limit_torque 9.296, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.0283540509218891
  gain_ta_length: 0.5546464256954962
  gain_sol_ta: 0.42046355480103526
  gain_gas: 0.8874824677808191
  gain_vas: 1.701457265122638
  trunk_gain_p: 2.4591915852279014
  trunk_gain_d: 0.1667962186846762
  trunk_reference_lean_deg: 7.821841783891643
  gain_ham_swing: 0.3285108996109875
  gain_glu_swing: 0.2641292388465837
  gain_hfl_length: 0.7463581323529562
  gain_ham_hfl_length: 4.920606718998771
  gain_lean: 0.5747281235280525
