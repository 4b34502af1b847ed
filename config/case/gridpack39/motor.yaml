# ACMTBLU1: WECC single-phase A/C compressor performance model ("motor D"), the same
# parameters at every motor bus. Rstall and Xstall are per unit on the motor's own base.
# comp_lf = 0 in the source data means 1.0 (the PSS/E convention).
# Origin: see README.md in this folder (the same parameters as config/case/ieee39: the
# GridPACK motor records of this case are not public).
model: ACMTBLU1
params:
  tstall_s: 0.033
  trestart_s: 0.40
  tv_s: 0.02
  tf_s: 0.05
  comp_lf: 1.0
  comp_pf: 0.98
  vstall_pu: 0.50
  rstall_pu: 0.124
  xstall_pu: 0.114
  lfadj: 0.3
  kp1: 0.0
  np1: 1.0
  kq1: 6.0
  nq1: 2.0
  kp2: 12.0
  np2: 3.2
  kq2: 11.0
  nq2: 2.5
  vbrk_pu: 0.86
  frst: 0.20
  vrst_pu: 0.95
  cmpkpf: 1.0
  cmpkqf: -3.3
  vc1off_pu: 0.50
  vc2off_pu: 0.40
  vc1on_pu: 0.65
  vc2on_pu: 0.55
  tth_s: 15.0
  th1t: 1.0
  th2t: 2.9
  fuvr: 0.0
  uvtr1_pu: 0.5
  ttr1_s: 0.02
  uvtr2_pu: 0.90
  ttr2_s: 5.0
