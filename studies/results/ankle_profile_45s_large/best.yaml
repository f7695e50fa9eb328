# Best candidate of optimisation 'ankle_profile_45s_large' (geyer-sim optimize): total 3.82387, generation 39
# mean_speed_mps 1.396, cost_of_transport 3.824, speed 0, fall 0, fell 0, fall_time_s n/a
base: simulink
