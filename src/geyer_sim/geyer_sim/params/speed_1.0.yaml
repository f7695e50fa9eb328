# speed_1.0: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.0.yaml --out studies/results/speed_1.0
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.0 --variant speed_1.0
# Candidate: generation 95, candidate 2 (rank 0 by 10 s total
# 3.9811; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.0361 m/s, CoT 4.0014 J/(kg·m), stride 1.5677 s.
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
