# Best candidate of optimisation 'ankle_profile' (geyer-sim optimize): total 3.79235, generation 17
# mean_speed_mps 1.391, cost_of_transport 3.792, speed 0, fall 0, fell 0, fall_time_s n/a
base: simulink
