# Best candidate of optimisation 'speed_1.6' (geyer-sim optimize): total 4.19084, generation 23
# mean_speed_mps 1.551, cost_of_transport 4.1, speed 0, joint_limit_torque 9.125, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.1960285653056146
  gain_ta_length: 1.1265375825781905
  gain_sol_ta: 0.3858523524386248
  gain_gas: 1.0817150750440958
  gain_vas: 1.1725635377461243
  trunk_gain_p: 1.7835736504402222
  trunk_gain_d: 0.2004102298806419
  trunk_reference_lean_deg: 6.4428925436005855
  gain_ham_swing: 0.6460543263927587
  gain_glu_swing: 0.48233763071017266
  gain_hfl_length: 0.49252006280859667
  gain_ham_hfl_length: 4.031802525341122
  gain_lean: 1.2771427966923472
initial_state:
  forward_velocity_m_s: 1.2437060554355854
