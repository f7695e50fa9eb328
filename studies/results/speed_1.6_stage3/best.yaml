# Best candidate of optimisation 'speed_1.6_stage3' (geyer-sim optimize): total 3.88247, generation 38
# mean_speed_mps 1.588, cost_of_transport 3.808, speed 0, joint_limit_torque 7.48, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.1879005073231563
  gain_ta_length: 1.2507037771806764
  offset_ta_length: 0.7124905959529854
  gain_sol_ta: 0.4058379831735208
  gain_gas: 1.0457859485849363
  prestim_vas: 0.06074041385796712
  gain_vas: 1.2964585231092873
  trunk_gain_p: 1.5736183756093363
  trunk_gain_d: 0.21046409468987526
  trunk_reference_lean_deg: 7.544365786009855
  swing_initiation_step: 0.24437835416181036
  gain_ham_swing: 0.6406034190212301
  gain_glu_swing: 0.4737782236856548
  gain_hfl_length: 0.41749337369454076
  offset_hfl_length: 0.5670385523008031
  gain_ham_hfl_length: 4.4421206855749995
  offset_ham_length: 0.9218382735661552
  gain_lean: 1.359245553459166
initial_state:
  forward_velocity_m_s: 1.2329374236985908
