# speed_1.35: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1.35 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.35.yaml --out studies/results/speed_1.35
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.35 --variant speed_1.35
# Candidate: generation 92, candidate 6 (rank 0 by 10 s total
# 3.88; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.3963 m/s, CoT 3.8920 J/(kg·m), stride 1.1420 s.
# The same with the reference integrator (RK4, 25 µs): speed 1.4085 m/s, CoT 3.8940 J/(kg·m).
base: simulink
reflexes:
  gain_sol: 1.2328381705588254
  gain_ta_length: 1.2119915571187754
  gain_sol_ta: 0.40559024866126137
  gain_gas: 1.1179789222680523
  gain_vas: 1.162863225741563
  trunk_gain_p: 1.9197328973795869
  trunk_gain_d: 0.18843965188791084
  trunk_reference_lean_deg: 5.9876392144009785
  gain_ham_swing: 0.6588888399167881
  gain_glu_swing: 0.48182305659817515
  gain_hfl_length: 0.4583671406313814
  gain_ham_hfl_length: 4.189700829443435
  gain_lean: 1.1323463931149393
