# The GridPACK case (issue 23): GridPACK's public 39-bus data and GridPACK's simulation
# choices, as a second case beside the default one.
#   snakemake --cores 2 --configfile config/gridpack.yaml
#   safeshed simulate --config config/gridpack.yaml ...
# Keys here override config/config.yaml key by key (lists replace lists); the data and every
# transcription choice: config/case/gridpack39/README.md.

# Its own outputs, so that the two cases never share a file (case artifact, training runs,
# figures, paper).
results_dir: results/gridpack
logs_dir: results/gridpack/logs
figures_dir: results/gridpack/figures
paper_pdf: results/gridpack/paper/replication.pdf
# Its paper's data, and its published trainings (paper/data/gridpack/trainings/), are
# committed beside the default case's.
paper_data_dir: paper/data/gridpack
# Its paper reads this case alone (the default case's paper reads both).
paper_compare: null

case:
  name: gridpack39_fidvr
  tables_dir: config/case/gridpack39
  # The tables already hold the load-centre buses 504, 507, 508, 518, their transformers and
  # their single load records (as GridPACK's raw file does): no bus to add.
  load_centre:
    buses: []
  # GridPACK's ACMTBLU1 takes acload_perc = 0.43 of its load record's P (acmotor.cpp), and
  # the record is the whole bus load here; its Q comes from CompPF, the rest of the bus is a
  # constant admittance (dsf_components.cpp), as the build's motor record and Y_comp do.
  motor_share: 0.43

simulation:
  # ACMTBLU1's Q0 from CompPF at the power-flow voltage (acmotor.cpp's init).
  q0_rule: b
  # The motors' discrete logic once per step, after it (acmotor.cpp's post-process).
  motor_logic: per_step
  # GridPACK's contactor: the dropout ramp applies while the voltage rises too.
  contactor_rule: gridpack
  # GridPACK's thermal protection: a running part A heats with the last step's |S| over the
  # present |V| (a fault's collapse heats it past Th2t, so A trips when it stalls), a running
  # part B with nothing (its current goes into A's variable), and the trip fractions are set
  # only while a part is stalled (acmotor.cpp, predictor/corrector and post-process).
  motor_thermal: gridpack
  # A GENSAL loaded above its MBASE in the power flow runs on 1.2 |S| (genrou.cpp and
  # gensal.cpp, load): units 30 and 31 here (tests/case/test_gridpack_case.py).
  machine_base_rule: gridpack
  # GridPACK's GENSAL saturation, E'q S(E'q) with S(x) = B (x - A)^2 (gensal.cpp, Sat).
  machine_saturation: gridpack
  # Pm divided by speed, as GridPACK's machine models (the default, said here on purpose).
  swing_equation: power
  # A part B that restarts does not stall again: GridPACK's stall timer runs only while part
  # A runs (the default, said here on purpose).
  b_restall: false
  # GridPACK's full-Y bus fault (dsf_components.cpp, mode onFY) adds -j1e9 pu to the faulted
  # bus's diagonal at commit bea5ce1a: a fault reactance of 1e-9 pu.
  fault:
    x_pu: 1.0e-9

# The sensitivity study's variants that change something in this case: the motor share,
# motor logic, reactive base, contactor, thermal and 1e-9-pu fault variants are this case's own
# settings already; motor_share_0.172 is GridPACK's sizing of the default case's record '2'
# (this case's single records are sized so by motor_share 0.43); and these tables have no
# commented-out records for gen31_restored.
sensitivity:
  variants: [default, swing_torque, fault_x_1e-5, fault_x_0.001, fault_x_0.01, fault_x_0.02,
             fault_x_0.05, fault_x_0.1, static_zp, static_zip, control_step_0.05]

# The bus-4 and bus-7 envelopes are reachable on this case (the feasibility search finds a
# schedule for every training and evaluation fault, results/gridpack/feasibility/), so the
# paper's pair is trained on it with the default seeds (0 to 9): claims C1 to C4 per case.
trained_methods: [ars, sars]
