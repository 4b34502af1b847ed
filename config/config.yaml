# safeshed: every value of the experiments. config/README.md explains each key (its table is
# generated from the descriptions in workflow/schemas/config.schema.yaml).
# Run with `snakemake --cores 2`; override with `--configfile other.yaml` or `--config key=value`.

# Folder under which every output of a run is written (git-ignored).
results_dir: results
# Folder of the per-rule logs and benchmark tables (git-ignored).
logs_dir: logs
# Where a run writes its figures and the replication paper. The default run's are committed
# (figures/, paper/) so a reader sees them without running anything.
figures_dir: figures
paper_pdf: paper/replication.pdf
# Every file the paper reads, copied (committed with the default run's paper).
paper_data_dir: paper/data
# The second case the paper reads beside this one (docs/cases.md): its files in data_dir,
# which its own run writes (snakemake --cores 2 --configfile config/gridpack.yaml); null: this
# case alone.
paper_compare: {name: GridPACK case, data_dir: paper/data/gridpack,
                configfile: config/gridpack.yaml}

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
  # Add generator 31's IEEET1 exciter and TGOV1 governor, which the authors' case file
  # comments out (config/case/ieee39/README.md); false runs the case as the authors did.
  restore_commented_out: false
  power_flow:
    tolerance_pu: 1.0e-10
    max_iterations: 30

simulation:
  # Fixed integration step (modified Euler); the paper's GridPACK used 5 ms.
  step_s: 0.005
  # Simulated time of a run from the flat start.
  horizon_s: 10.0
  # A/C motor models active at case.motor_buses; false runs their records as static loads.
  motors: true
  # ACMTBLU1 reactive base: 'a' (WECC/PowerWorld, CompPF holds at 1 pu) or 'b' (GridPACK).
  q0_rule: a
  # Swing equation of the machines: 'power' (PSS/E, GridPACK: Pm divided by speed) or
  # 'torque' (ANDES: 2H dw/dt = Pm - D dw - Te), for comparisons with ANDES.
  swing_equation: power
  # Give a restarted motor part B its own stall timer (GridPACK and InterPSS do not).
  b_restall: false
  # When the A/C motors' discrete logic acts: 'convergent' (contactor within the step,
  # measured voltage integrated exactly, regions re-classified after events: meets the step
  # convergence bound at 5 ms) or 'per_step' (PSS/E, GridPACK: contactor and regions once per
  # step, after it); see config/README.md.
  motor_logic: convergent
  # The A/C motors' contactor on recovery: 'wecc' (reclose ramp only, WECC) or 'gridpack'
  # (GridPACK's acmotor.cpp: the dropout ramp applies while the voltage rises too).
  contactor_rule: wecc
  # The A/C motors' thermal protection: 'wecc' (the current at the present voltage, WECC) or
  # 'gridpack' (GridPACK's acmotor.cpp: the last step's power over the present voltage, so a
  # fault trips part A thermally when it stalls; part B does not heat while it runs).
  motor_thermal: wecc
  # The base of a GENROU or GENSAL loaded above its MBASE in the power flow: 'psse' (its
  # MBASE) or 'gridpack' (1.2 |S|, per-unit data unchanged: GridPACK's genrou.cpp, gensal.cpp).
  machine_base_rule: psse
  # GENROU and GENSAL saturation: 'psse' (PSS/E's scaled quadratic) or 'gridpack' (E'q S(E'q)
  # on the d axis only, S(x) = B (x - A)^2: GridPACK's genrou.cpp, gensal.cpp).
  machine_saturation: psse
  # Static loads: shares of P and Q that are constant current and constant power; the rest
  # is constant impedance (the default: all constant impedance).
  static_load:
    p_current: 0.0
    p_power: 0.0
    q_current: 0.0
    q_power: 0.0
    # Constant-power and constant-current parts become constant impedance below this
    # voltage (PSS/E's PQBRAK).
    impedance_below_pu: 0.7
  # Three-phase bus fault: applied at start_s, self-cleared after the task's duration.
  # r_pu + j x_pu is the fault impedance (system pu); 1e-6 pu is a bolted fault.
  fault:
    start_s: 1.0
    r_pu: 0.0
    x_pu: 1.0e-6
  # Newton solution of the network with the nonlinear (motor) injections.
  network:
    tolerance_pu: 1.0e-8
    max_iterations: 20
  # A run is flagged as out of step once the rotor-angle spread exceeds this; with
  # stop: true it also ends there (status "lost synchronism").
  loss_of_synchronism:
    angle_spread_deg: 180.0
    stop: false

# The transient voltage recovery criterion (paper, Fig. 1): after fault clearing, observed
# voltages must stay at or above min_v_pu[k] from after_clearing_s[k] on (k = 0 from clearing).
envelope:
  after_clearing_s: [0.0, 0.33, 0.5, 1.5]
  min_v_pu: [0.7, 0.8, 0.9, 0.95]

# Reward of eq. 1 (coefficients from the authors' configurations) and the episode's end.
reward:
  c1: 260.0
  c2: 150.0
  c3: 3.0
  pre_fault_penalty: 100.0
  unstable_reward: -1000.0
  unstable_after_clearing_s: 4.0
  unstable_v_pu: 0.95
  action_tolerance: 1.0e-4
  max_v_pu: 1.5

# The load-shedding environment.
environment:
  control_step_s: 0.1
  sample_s: 0.02
  history: 10
  max_shed_per_step: 0.2

# Fault tasks: training = every bus x every duration (0.0: no fault); evaluation as listed.
faults:
  training:
    buses: [4, 15, 21]
    durations_s: [0.0, 0.15, 0.28]
  evaluation:
    - {bus: 4, duration_s: 0.15}
    - {bus: 7, duration_s: 0.15}
  # Generalisation grid: every bus without a generator x these durations.
  grid:
    durations_s: [0.05, 0.1, 0.15]

# ARS V2-t (Mania et al. 2018) with the authors' 39-bus settings; safe ARS adds lambda.
ars:
  iterations: 500
  directions: 16          # N
  top_directions: 8       # b
  step_size: 1.0          # alpha
  noise: 2.0              # nu
  decay: 0.995            # of alpha and nu, per iteration
  hidden: [32, 32]        # tanh MLP without biases; [] is the linear policy
  normalize_observations: true
  init_scale: 0.0         # initial weights ~ N(0, init_scale^2); 0: all zero
  lambda_init: 1.0        # not given by the paper
  lambda_min: 1.0e-3
  lambda_max: 1000.0
  lambda_step: 1.0        # eta of the dual-gradient rule
  checkpoint_every: 10

# Training methods: the key is the {method} wildcard of results/train/{method}/seed{seed}/.
# Besides the ARS keys, an entry may set: tasks (all, or feasible: the training tasks the
# feasibility search finds some schedule makes safe), environment (keys of the environment
# section it trains and is evaluated in) and seeds (default: the seeds below).
methods:
  ars: {safe: false}
  sars: {safe: true, lambda_rule: heuristic}
  sars_dual: {safe: true, lambda_rule: dual_gradient, seeds: [0, 1, 2, 3, 4]}
  # issue 17 part 5: safe ARS where safety is reachable, so that lambda is not held at its cap
  sars_feasible: {safe: true, lambda_rule: heuristic, tasks: feasible, seeds: [0, 1, 2, 3, 4]}
  # issue 17 part 4: the sensitivity variant control_step_0.05 (safeshed.eval.sensitivity),
  # under which the bus-4 envelope is reachable
  sars_step005:
    safe: true
    lambda_rule: heuristic
    environment: {control_step_s: 0.05, sample_s: 0.01}
    seeds: [0, 1, 2, 3, 4]

# The methods the workflow trains and evaluates (keys of methods), each with its seeds.
trained_methods: [ars, sars, sars_dual, sars_feasible, sars_step005]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]

# Where the rollouts of a training run: joblib backend 'loky' (processes on this machine),
# 'threading', 'dask' (dask_scheduler: address of a distributed scheduler; empty starts a
# local cluster) or 'ray' (an existing Ray cluster). Results do not depend on it.
parallel:
  backend: loky
  dask_scheduler: ""

# Published trainings (docs/publishing.md): a training committed under
# <paper_data_dir>/trainings/ with the key of everything that decides its bits is copied, not
# trained again, by a run of the same key; false trains every run from scratch.
training:
  reuse_published: true

# Faults whose no-control trajectories the workflow writes (results/no_control/).
no_control_faults:
  - {bus: 4, duration_s: 0.15}
  - {bus: 4, duration_s: 0.28}
  - {bus: 7, duration_s: 0.15}
  - {bus: 15, duration_s: 0.15}
  - {bus: 21, duration_s: 0.15}

# Baselines of every comparison besides "no control": a rule-based under-voltage load
# shedding relay at each controlled bus (two definite-time stages, each trips once; the
# bus's own voltage; safeshed/eval/uvls.py).
baselines:
  uvls:
    stages:
      - {below_v_pu: 0.80, delay_s: 0.15, shed_fraction: 0.20}
      - {below_v_pu: 0.75, delay_s: 0.10, shed_fraction: 0.30}

# Evaluation and figures.
evaluation:
  # Seed whose policies the paper's figures show (fig3 to fig6); the tables use every seed.
  figure_seed: 0
  # The paper's pair: standard ARS and safe ARS (keys of methods).
  standard_method: ars
  safe_method: sars
  # Level of the intervals over seeds.
  confidence: 0.95

# What any policy could do (safeshed/eval/feasibility.py): for each training and evaluation
# fault, a search of the action space for a schedule that meets the envelope. A grid of whole
# steps (max_shed_per_step at consecutive control steps, 0 .. grid_steps per bus, every
# combination, from each of the first start_steps control steps of the fault on), then
# bisection of the last step of each bus in the least-MW feasible grid schedules.
# Episodes per fault: start_steps x (grid_steps + 1)^3 - (start_steps - 1)
# + refine_candidates x 3 x bisections at most (709 here).
feasibility:
  grid_steps: 5
  start_steps: 3
  refine_candidates: 3
  bisections: 7

# Sensitivity of the evaluation faults' results to the modelling choices, one at a time
# (safeshed.settings.sensitivity.VARIANTS): no control, critical clearing time, max_shed and
# the feasibility search under each; with pairs, also under every pair of them that set no
# key in common (results/sensitivity/sensitivity_pairs.csv).
sensitivity:
  variants: all
  cct_max_s: 0.5
  feasibility: true
  pairs: true
