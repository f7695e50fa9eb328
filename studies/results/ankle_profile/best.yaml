# Best candidate of optimisation 'ankle_profile' (geyer-sim optimize): total 3.78561, generation 16
# mean_speed_mps 1.396, cost_of_transport 3.786, speed 0, fall 0, fell 0, fall_time_s n/a
base: simulink
