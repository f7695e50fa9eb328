# Best candidate of optimisation 'speed_1.0' (geyer-sim optimize): total 3.98115, generation 95
# mean_speed_mps 1.045, cost_of_transport 3.891, speed 0, joint_limit_torque 8.97, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.041327126060422
  gain_ta_length: 0.6597446825824209
  gain_sol_ta: 0.27072070292452266
  gain_gas: 0.8990716109951259
  gain_vas: 1.7914092189853346
  trunk_gain_p: 2.2694712947047453
  trunk_gain_d: 0.17105819644068643
  trunk_reference_lean_deg: 7.602431620665536
  gain_ham_swing: 0.3373452150189145
  gain_glu_swing: 0.3475977623027068
  gain_hfl_length: 0.5259847529894792
  gain_ham_hfl_length: 3.5391293329399693
  gain_lean: 0.7758157854587352
