# Turbine-governor records (PSS/E DYR models), parameters in PSS/E order, per unit on the
# machine's MBASE. Generators 31 (swing) and 39 (classical equivalent) have none.
# Origin: see README.md in this folder.
- gen_bus: 30
  gen_id: "1"
  model: GAST
  params: {r: 0.05, t1_s: 0.40, t2_s: 0.10, t3_s: 3.0, at: 0.90, kt: 2.0, vmax_pu: 0.90, vmin_pu: 0.31, dturb: 0.0}
- gen_bus: 32
  gen_id: "1"
  model: IEESGO
  params: &ieesgo {t1_s: 0.0, t2_s: 0.0, t3_s: 0.02, t4_s: 0.673, t5_s: 3.0, t6_s: 0.45, k1: 14.3, k2: 0.70, k3: 1.0, pmax_pu: 10.0, pmin_pu: 0.50}
- gen_bus: 38
  gen_id: "1"
  model: IEESGO
  params: *ieesgo
- gen_bus: 33
  gen_id: "1"
  model: IEEEG1
  params: {jbus: 0, m: 0, k: 20.0, t1_s: 0.0, t2_s: 0.0, t3_s: 0.10, uo: 0.10, uc: -0.50, pmax_pu: 10.0, pmin_pu: 0.40,
           t4_s: 0.32, k1: 0.27, k2: 0.0, t5_s: 10.0, k3: 0.0, k4: 0.0, t6_s: 0.13, k5: 0.25, k6: 0.0, t7_s: 0.12, k7: 0.48, k8: 0.0}
- gen_bus: 36
  gen_id: "1"
  model: IEEEG1
  params: &ieeeg1_36 {jbus: 0, m: 0, k: 20.0, t1_s: 0.0, t2_s: 0.0, t3_s: 0.10, uo: 0.10, uc: -0.50, pmax_pu: 10.0, pmin_pu: 0.42,
           t4_s: 0.347, k1: 0.30, k2: 0.0, t5_s: 7.0, k3: 0.20, k4: 0.0, t6_s: 0.60, k5: 0.50, k6: 0.0, t7_s: 0.0, k7: 0.0, k8: 0.0}
- gen_bus: 37
  gen_id: "1"
  model: IEEEG1
  params: *ieeeg1_36
- gen_bus: 34
  gen_id: "1"
  model: TGOV1
  params: {r: 0.05, t1_s: 0.49, vmax_pu: 27.0, vmin_pu: 0.40, t2_s: 2.1, t3_s: 7.0, dt: 0.0}
- gen_bus: 35
  gen_id: "1"
  model: TGOV1
  params: {r: 0.05, t1_s: 0.49, vmax_pu: 33.0, vmin_pu: 0.40, t2_s: 2.1, t3_s: 7.0, dt: 0.0}
