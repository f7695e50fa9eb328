# speed_1.6: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic
# cost of transport at 1.6 m/s (study (a) of docs/optimization_results.md).
# Made by: geyer-sim optimize studies/speed_1.6_stage3.yaml --out studies/results/speed_1.6_stage3
# then: python studies/evaluate_studies.py speed-variant studies/results/speed_1.6_stage3 --variant speed_1.6
# Candidate: generation 38, candidate 13 (rank 0 by 30 s total
# 3.8825; the first of the ranking that walks 120 s in its speed band).
# 120 s walk: speed 1.5943 m/s, CoT 3.7945 J/(kg·m), stride 1.0794 s.
base: simulink
reflexes:
  gain_sol: 1.1879005073231563
  gain_ta_length: 1.2507037771806764
  offset_ta_length: 0.7124905959529854
  gain_sol_ta: 0.4058379831735208
  gain_gas: 1.0457859485849363
  prestim_vas: 0.06074041385796712
  gain_vas: 1.2964585231092873
  trunk_gain_p: 1.5736183756093363
  trunk_gain_d: 0.21046409468987526
  trunk_reference_lean_deg: 7.544365786009855
  swing_initiation_step: 0.24437835416181036
  gain_ham_swing: 0.6406034190212301
  gain_glu_swing: 0.4737782236856548
  gain_hfl_length: 0.41749337369454076
  offset_hfl_length: 0.5670385523008031
  gain_ham_hfl_length: 4.4421206855749995
  offset_ham_length: 0.9218382735661552
  gain_lean: 1.359245553459166
initial_state:
  forward_velocity_m_s: 1.2329374236985908
