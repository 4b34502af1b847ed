# safeshed: every value of the experiments. config/README.md explains each key.
# Run with `snakemake --cores 2`; override with `--configfile other.yaml` or `--config key=value`.

# Folder under which every output of a run is written (git-ignored).
results_dir: results
# Folder of the per-rule logs and benchmark tables (git-ignored).
logs_dir: logs

case:
  # Name of the case artifact: results/<results_dir>/case/<name>.npz
  name: ieee39_fidvr
  # The case's data tables (IEEE 39-bus, PSS/E version, with its dynamic data).
  tables_dir: config/case/ieee39
  # The FIDVR load centre: new 345 kV load buses fed from existing buses through a
  # transformer, as in the authors' case (R = 0, X = 0.003 pu, ratio 1.0, taps fixed).
  load_centre:
    transformer: {r_pu: 0.0, x_pu: 0.003, ratio_pu: 1.0}
    buses:
      - {bus: 4, load_bus: 504, move_load: true}
      - {bus: 7, load_bus: 507, move_load: true}
      - {bus: 8, load_bus: 508, move_load: true}
      - {bus: 18, load_bus: 518, move_load: false, added_p_mw: 163.2, added_q_mvar: 112.6}
  # Share of a motor bus's load (P and Q) carried by the A/C motor record (load id '2').
  motor_share: 0.40
  # Buses whose A/C motor model is active: the paper's three-motor case "3AC".
  # The four-motor variant "4AC" adds 508.
  motor_buses: [504, 507, 518]
  # Buses where the policy may shed load (the paper's "buses 4, 7, 18").
  controlled_buses: [504, 507, 518]
  # Buses whose voltage the policy observes and the envelope is checked on.
  observed_buses: [4, 7, 8, 18]
  power_flow:
    tolerance_pu: 1.0e-10
    max_iterations: 30
