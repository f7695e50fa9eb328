# Best candidate of optimisation 'speed_1.6_stage2' (geyer-sim optimize): total 10.1874, generation 13
# mean_speed_mps 1.489, cost_of_transport 4.003, speed 0.06128, joint_limit_torque 5.658, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.206858355146832
  gain_ta_length: 1.1245630181831783
  gain_sol_ta: 0.423577070484743
  gain_gas: 1.073023156053811
  gain_vas: 1.1468813423247082
  trunk_gain_p: 1.6147515180845962
  trunk_gain_d: 0.17594272116859197
  trunk_reference_lean_deg: 5.938507572277758
  gain_ham_swing: 0.6490586215048053
  gain_glu_swing: 0.46347008666925094
  gain_hfl_length: 0.46469193702184336
  gain_ham_hfl_length: 4.14688437744974
  gain_lean: 1.2651909354378548
initial_state:
  forward_velocity_m_s: 1.2707834945604128
