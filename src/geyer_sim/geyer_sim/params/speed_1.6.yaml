# speed_1.6: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1.6 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.6_stage4.yaml --out studies/results/speed_1.6_stage4
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.6_stage4 --variant speed_1.6
# Candidate: generation 46, candidate 9 (rank 0 by 30 s total
# 3.9047; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.5963 m/s, CoT 3.8089 J/(kg·m), stride 0.9859 s.
# The same with the reference integrator (RK4, 25 µs): speed 1.6026 m/s, CoT 3.8215 J/(kg·m).
base: simulink
reflexes:
  gain_sol: 1.4377088523106
  gain_ta_length: 0.6786444072578606
  offset_ta_length: 0.771748258135833
  gain_sol_ta: 0.5267321441205621
  gain_gas: 1.0251863112686732
  prestim_vas: 0.07614726494491338
  gain_vas: 1.7983503289661602
  trunk_gain_p: 1.9321692447859804
  trunk_gain_d: 0.22814548169252116
  trunk_reference_lean_deg: 5.158261703778088
  swing_initiation_step: 0.38940148827180465
  gain_ham_swing: 0.7186951838983465
  gain_glu_swing: 0.6047633229555673
  gain_hfl_length: 0.6315073050590043
  offset_hfl_length: 0.5085173608442884
  gain_ham_hfl_length: 4.450131984625041
  offset_ham_length: 0.7937405034798967
  gain_lean: 1.1237900548726634
initial_state:
  forward_velocity_m_s: 1.0077676133351834
