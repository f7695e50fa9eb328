# speed_1.0: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.0.yaml --out studies/results/speed_1.0
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.0 --variant speed_1.0
# Candidate: generation 99, candidate 5 (rank 0 by 10 s total
# 3.9195; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.0372 m/s, CoT 3.9410 J/(kg·m), stride 1.5735 s.
# The same with the reference integrator (RK4, 25 µs): speed 1.0343 m/s, CoT 3.9541 J/(kg·m).
base: simulink
reflexes:
  gain_sol: 1.0283540509218891
  gain_ta_length: 0.5546464256954962
  gain_sol_ta: 0.42046355480103526
  gain_gas: 0.8874824677808191
  gain_vas: 1.701457265122638
  trunk_gain_p: 2.4591915852279014
  trunk_gain_d: 0.1667962186846762
  trunk_reference_lean_deg: 7.821841783891643
  gain_ham_swing: 0.3285108996109875
  gain_glu_swing: 0.2641292388465837
  gain_hfl_length: 0.7463581323529562
  gain_ham_hfl_length: 4.920606718998771
  gain_lean: 0.5747281235280525
