# speed_1.35: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1.35 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.35.yaml --out studies/results/speed_1.35
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.35 --variant speed_1.35
# Candidate: generation 14, candidate 1 (rank 1 by 10 s total
# 3.9141; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.3989 m/s, CoT 3.8960 J/(kg·m), stride 1.1140 s.
base: simulink
reflexes:
  gain_sol: 1.2354610888114963
  gain_ta_length: 0.9620463162532447
  gain_sol_ta: 0.37914032154873545
  gain_gas: 1.1004811886999755
  gain_vas: 1.1915056238294492
  trunk_gain_p: 1.94328872464412
  trunk_gain_d: 0.1832001915705798
  trunk_reference_lean_deg: 5.4911545828917605
  gain_ham_swing: 0.6784636656592756
  gain_glu_swing: 0.49660349812743865
  gain_hfl_length: 0.5221699536925195
  gain_ham_hfl_length: 4.186765355455332
  gain_lean: 1.0673106193934028
