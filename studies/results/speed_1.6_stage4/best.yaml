# Best candidate of optimisation 'speed_1.6_stage4' (geyer-sim optimize): total 3.90468, generation 46
# mean_speed_mps 1.596, cost_of_transport 3.802, speed 0, joint_limit_torque 10.24, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.4377088523106
  gain_ta_length: 0.6786444072578606
  offset_ta_length: 0.771748258135833
  gain_sol_ta: 0.5267321441205621
  gain_gas: 1.0251863112686732
  prestim_vas: 0.07614726494491338
  gain_vas: 1.7983503289661602
  trunk_gain_p: 1.9321692447859804
  trunk_gain_d: 0.22814548169252116
  trunk_reference_lean_deg: 5.158261703778088
  swing_initiation_step: 0.38940148827180465
  gain_ham_swing: 0.7186951838983465
  gain_glu_swing: 0.6047633229555673
  gain_hfl_length: 0.6315073050590043
  offset_hfl_length: 0.5085173608442884
  gain_ham_hfl_length: 4.450131984625041
  offset_ham_length: 0.7937405034798967
  gain_lean: 1.1237900548726634
initial_state:
  forward_velocity_m_s: 1.0077676133351834
