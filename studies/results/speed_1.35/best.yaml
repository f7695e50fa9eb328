# Best candidate of optimisation 'speed_1.35' (geyer-sim optimize): total 3.90028, generation 23
# mean_speed_mps 1.396, cost_of_transport 3.844, speed 0, joint_limit_torque 5.671, fall 0, fell 0, fall_time_s n/a
base: simulink
reflexes:
  gain_sol: 1.247096703029968
  gain_ta_length: 0.9224100813001405
  gain_sol_ta: 0.3687225660680915
  gain_gas: 1.0736730127420668
  gain_vas: 1.2317756686101604
  trunk_gain_p: 1.870024895016193
  trunk_gain_d: 0.17878623244227898
  trunk_reference_lean_deg: 5.191658006010064
  gain_ham_swing: 0.6811900268133244
  gain_glu_swing: 0.5044250859927095
  gain_hfl_length: 0.5289747381245666
  gain_ham_hfl_length: 4.03614717474213
  gain_lean: 1.0804028544043132
