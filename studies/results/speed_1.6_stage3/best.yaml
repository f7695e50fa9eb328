# Best candidate of optimisation 'speed_1.6_stage3' (geyer-sim optimize): total 10.3704, generation 36
# mean_speed_mps 1.487, cost_of_transport 3.992, speed 0.06336, joint_limit_torque 4.233, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.136443951763976
  gain_ta_length: 1.1549307177543315
  offset_ta_length: 0.6774995881682215
  gain_sol_ta: 0.4065582359214537
  gain_gas: 1.089149674510371
  prestim_vas: 0.08896299205734597
  gain_vas: 1.0673067032120809
  trunk_gain_p: 1.4944906280283448
  trunk_gain_d: 0.22182184922774295
  trunk_reference_lean_deg: 6.565108133277953
  swing_initiation_step: 0.283322838980611
  gain_ham_swing: 0.6197288985626244
  gain_glu_swing: 0.4349332682574822
  gain_hfl_length: 0.4907251627640627
  offset_hfl_length: 0.6539874188124171
  gain_ham_hfl_length: 4.717983797518899
  offset_ham_length: 0.8848252559331788
  gain_lean: 1.4054183384434644
initial_state:
  forward_velocity_m_s: 1.1348732646577346
