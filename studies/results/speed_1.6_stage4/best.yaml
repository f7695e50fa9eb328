# Best candidate of optimisation 'speed_1.6_stage4' (geyer-sim optimize): total 3.92308, generation 59
# mean_speed_mps 1.588, cost_of_transport 3.8, speed 0, joint_limit_torque 12.33, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.3611444202536902
  gain_ta_length: 0.9286403758690029
  offset_ta_length: 0.7366385090108598
  gain_sol_ta: 0.4372542978721
  gain_gas: 0.9563092749581273
  prestim_vas: 0.1431203176928548
  gain_vas: 1.2788424381028176
  trunk_gain_p: 2.2779821329210717
  trunk_gain_d: 0.14426412888924955
  trunk_reference_lean_deg: 8.15063414123586
  swing_initiation_step: 0.35357469808777797
  gain_ham_swing: 0.7193383465244286
  gain_glu_swing: 0.6246000013455111
  gain_hfl_length: 0.4774425097542668
  offset_hfl_length: 0.5509871161411272
  gain_ham_hfl_length: 5.897246485790104
  offset_ham_length: 0.8831680070117636
  gain_lean: 1.280571611959324
initial_state:
  forward_velocity_m_s: 1.2964888147927711
