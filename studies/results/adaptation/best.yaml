# Best candidate of optimisation 'adaptation' (geyer-sim optimize): total 3.79423, generation 38
# mean_speed_mps 1.391, cost_of_transport 3.745, speed 0, joint_limit_torque 4.89, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.1347972168502651
  gain_ta_length: 0.8781429239887684
  gain_sol_ta: 0.38392903009792656
  gain_gas: 1.0411697938574145
  gain_vas: 1.1729069421671094
  trunk_gain_p: 1.766641435209999
  trunk_gain_d: 0.21689210936681547
  trunk_reference_lean_deg: 6.310259121821885
  gain_ham_swing: 0.6128307515725182
  gain_glu_swing: 0.4920811901666878
  gain_hfl_length: 0.48920685447517137
  gain_ham_hfl_length: 3.9163240690700056
  gain_lean: 1.0707876439597381
