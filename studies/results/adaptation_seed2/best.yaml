# Best candidate of optimisation 'adaptation_seed2' (geyer-sim optimize): total 3.79509, generation 38
# mean_speed_mps 1.399, cost_of_transport 3.755, speed 0, joint_limit_torque 3.984, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.1454887097745958
  gain_ta_length: 1.053195824339242
  gain_sol_ta: 0.37679222174771543
  gain_gas: 1.0886766005387818
  gain_vas: 1.234636350371705
  trunk_gain_p: 1.899421469561823
  trunk_gain_d: 0.18339531344019533
  trunk_reference_lean_deg: 6.690102782885379
  gain_ham_swing: 0.6190461788855595
  gain_glu_swing: 0.5123630036571268
  gain_hfl_length: 0.48629126677095363
  gain_ham_hfl_length: 3.953824786508517
  gain_lean: 1.145486785648624
