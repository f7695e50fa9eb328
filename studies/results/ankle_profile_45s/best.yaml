# Best candidate of optimisation 'ankle_profile_45s' (geyer-sim optimize): total 3.80819, generation 14
# mean_speed_mps 1.396, cost_of_transport 3.808, speed 0, fall 0, fell 0, fall_time_s n/a
base: simulink
