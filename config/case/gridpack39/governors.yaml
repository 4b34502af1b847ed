# Turbine-governor records of GridPACK's 39-bus case: WSIEG1 on all ten units, identical, in
# PSS/E order, per unit on each machine's MBASE. DB1 = ERR = DB2 = 0 and a gate-valve table of
# ten zeros (no table): as the data give them. Origin: see README.md in this folder.
- gen_bus: 30
  gen_id: "1"
  model: WSIEG1
  params: &wsieg1 {jbus: 0, m: 0, k: 25.0, t1_s: 0.0, t2_s: 0.0, t3_s: 0.1, uo: 1.0, uc: -10.0, pmax_pu: 1.01, pmin_pu: 0.0,
           t4_s: 0.3, k1: 1.0, k2: 0.0, t5_s: 0.0, k3: 0.0, k4: 0.0, t6_s: 0.0, k5: 0.0, k6: 0.0, t7_s: 0.0, k7: 0.0, k8: 0.0,
           db1: 0.0, err: 0.0, db2: 0.0, gv1_pu: 0.0, pgv1_pu: 0.0, gv2_pu: 0.0, pgv2_pu: 0.0, gv3_pu: 0.0, pgv3_pu: 0.0,
           gv4_pu: 0.0, pgv4_pu: 0.0, gv5_pu: 0.0, pgv5_pu: 0.0, iblock: 0}
- gen_bus: 31
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 32
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 33
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 34
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 35
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 36
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 37
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 38
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
- gen_bus: 39
  gen_id: "1"
  model: WSIEG1
  params: *wsieg1
