$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the safeshed workflow (config/config.yaml). Every key has a description;
  config/README.md's table of keys is generated from them (safeshed.config.key_table).
  Every number must be finite; safeshed.config checks that and the rules between keys.
$defs:
  # the keys of the environment section: the section itself requires all, a method's
  # override (methods.<name>.environment) any of them
  environment:
    type: object
    additionalProperties: false
    properties:
      control_step_s:
        description: a control step; a whole number of samples
        type: number
        exclusiveMinimum: 0
      sample_s:
        description: observations are sampled at this interval; a whole number of integration steps
        type: number
        exclusiveMinimum: 0
      history:
        description: samples in an observation (10 x 7 = 70 numbers); 1 works too
        type: integer
        minimum: 1
      max_shed_per_step:
        description: >-
          an action lies in [-max_shed_per_step, 0]: the fraction of a controlled bus's
          initial load shed in the step
        type: number
        exclusiveMinimum: 0
        maximum: 1
type: object
additionalProperties: false
required: [results_dir, logs_dir, case, simulation, envelope, reward, environment, faults,
           ars, methods, seeds, parallel, training, no_control_faults, figures_dir, paper_pdf,
           paper_data_dir,
           baselines, evaluation, trained_methods, feasibility, sensitivity]
properties:
  results_dir:
    description: folder of every output of a run (git-ignored)
    type: string
    minLength: 1
  logs_dir:
    description: folder of the per-rule logs and `benchmark:` tables
    type: string
    minLength: 1
  figures_dir:
    description: where the figures and their `MANIFEST.json` go (the default run's are committed)
    type: string
    minLength: 1
  paper_pdf:
    description: the compiled replication paper (from `paper/replication.typ`)
    type: string
    pattern: "\\.pdf$"
  paper_data_dir:
    description: >-
      where the paper's rule copies every file the paper reads (summary, tables, `inputs.json`,
      the trained policies under `policies/<method>/seed<seed>.npz`) and compiles from those
      copies, so that the committed data are exactly what the paper read
    type: string
    minLength: 1
  paper_compare:
    description: >-
      a second case the paper reads beside this one (its claims, feasibility and sensitivity,
      side by side); `null` or absent: none. Its folder's `summary.json`, `feasibility.csv`,
      `sensitivity.csv` and `sensitivity_pairs.csv`, which that case's own run writes, are
      the paper rule's inputs; the folder must lie inside `paper_data_dir`, so that the
      committed data are exactly what the paper read. `--config paper_compare=` turns it off
    type: [object, "null"]
    additionalProperties: false
    required: [name, data_dir, configfile]
    properties:
      name:
        description: the compared case's name in the paper (its table's columns, its text)
        type: string
        minLength: 1
      data_dir:
        description: that case's paper data folder (its `paper_data_dir`)
        type: string
        minLength: 1
      configfile:
        description: >-
          the configuration whose run writes that folder (`snakemake --cores 2 --configfile
          <configfile>`), named by the error when the folder lacks a file
        type: string
        minLength: 1
  case:
    type: object
    additionalProperties: false
    required: [name, tables_dir, load_centre, motor_share, motor_buses, controlled_buses,
               observed_buses, restore_commented_out, power_flow]
    properties:
      name:
        description: name of the case artifact `<results_dir>/case/<name>.npz` and its reports
        type: string
        pattern: "^[A-Za-z0-9_.-]+$"
      tables_dir:
        description: >-
          the case's data tables (see `config/case/ieee39/README.md`); a relative path is
          taken from the project folder, wherever `safeshed` runs
        type: string
        minLength: 1
      load_centre:
        type: object
        additionalProperties: false
        required: [transformer, buses]
        properties:
          transformer:
            type: object
            additionalProperties: false
            required: [r_pu, x_pu, ratio_pu]
            properties:
              r_pu:
                description: resistance of each load-centre transformer (pu on 100 MVA)
                type: number
                minimum: 0
              x_pu:
                description: reactance of each load-centre transformer (pu on 100 MVA)
                type: number
              ratio_pu:
                description: fixed ratio of each load-centre transformer (no tap changing)
                type: number
                exclusiveMinimum: 0
          buses:
            description: >-
              the FIDVR modification: for each entry a new 345 kV bus `load_bus` fed from `bus`
              through the load-centre transformer
            type: array
            items:
              type: object
              additionalProperties: false
              required: [bus, load_bus, move_load]
              properties:
                bus:
                  description: existing bus that feeds the new load bus
                  type: integer
                  minimum: 1
                load_bus:
                  description: number of the new load bus (not a bus of the tables)
                  type: integer
                  minimum: 1
                move_load:
                  description: "`true` moves all load records of `bus` to `load_bus`"
                  type: boolean
                added_p_mw:
                  description: active power of a load added at `load_bus` (MW; default 0)
                  type: number
                added_q_mvar:
                  description: reactive power of a load added at `load_bus` (MVAr; default 0)
                  type: number
      motor_share:
        description: >-
          share of each motor bus's load (P and Q) carried by the A/C motor record, load id
          `'2'`; the rest is the static record `'1'`
        type: number
        minimum: 0
        maximum: 1
      motor_buses:
        description: >-
          buses whose A/C motor model is active: the paper's "3AC" case; `[504, 507, 508, 518]`
          is the "4AC" variant
        type: array
        uniqueItems: true
        items: {type: integer, minimum: 1}
      controlled_buses:
        description: >-
          buses where load may be shed (the paper's "buses 4, 7, 18"); each must carry load
        type: array
        uniqueItems: true
        minItems: 1
        items: {type: integer, minimum: 1}
      observed_buses:
        description: buses whose voltage magnitudes are observed and checked against the envelope
        type: array
        uniqueItems: true
        minItems: 1
        items: {type: integer, minimum: 1}
      restore_commented_out:
        description: >-
          add the records the authors' case file comments out, generator 31's IEEET1 exciter
          and TGOV1 governor (`exciters_commented_out.csv`, `governors_commented_out.yaml` of
          `tables_dir`); `false`: generator 31 as the authors ran it, without either
        type: boolean
      power_flow:
        type: object
        additionalProperties: false
        required: [tolerance_pu, max_iterations]
        properties:
          tolerance_pu:
            description: >-
              Newton power flow converges when every P and Q mismatch is below this (pu on the
              system base)
            type: number
            exclusiveMinimum: 0
          max_iterations:
            description: Newton iterations before the build fails with the worst buses named
            type: integer
            minimum: 1
  simulation:
    type: object
    additionalProperties: false
    required: [step_s, horizon_s, motors, q0_rule, swing_equation, b_restall, motor_logic,
               contactor_rule, motor_thermal, machine_base_rule, machine_saturation,
               static_load, fault, network, loss_of_synchronism]
    properties:
      step_s:
        description: >-
          fixed integration step (modified Euler, the paper's GridPACK setting); events fall on
          step boundaries, so horizon, fault start and durations are whole numbers of steps; at most
          0.1 s
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
      horizon_s:
        description: >-
          simulated time of a run; at most 60 s, as a run keeps every step in memory
        type: number
        exclusiveMinimum: 0
        maximum: 60
      motors:
        description: >-
          A/C motor models active at `case.motor_buses`; `false` runs those records as static
          loads (`safeshed simulate --no-motors`)
        type: boolean
      q0_rule:
        description: >-
          ACMTBLU1 reactive base: `a` CompPF holds at 1 pu (WECC/PowerWorld), `b` at the
          power-flow voltage (GridPACK)
        enum: [a, b]
      swing_equation:
        description: >-
          `power`: PSS/E and GridPACK form, mechanical power divided by speed; `torque`: ANDES
          form 2H dω/dt = Pm − D Δω − Te (for peer comparisons)
        enum: [power, torque]
      b_restall:
        description: give a restarted motor part B its own stall timer (GridPACK and InterPSS do not)
        type: boolean
      motor_logic:
        description: >-
          when the A/C motors' discrete logic acts. `convergent`: the contactor follows V_m
          inside the step, V_m is integrated exactly for a voltage linear over the step, and
          the regions are re-classified after every event; meets the step-convergence bound at
          5 ms. `per_step`: once per step, after it, as in PSS/E and GridPACK (first-order
          convergence in the step)
        enum: [per_step, convergent]
      contactor_rule:
        description: >-
          the A/C motors' contactor on recovery. `wecc`: only the fraction that dropped out
          at the lowest voltage recloses, along the reclose ramp Vc2on to Vc1on (the WECC description);
          `gridpack`: GridPACK's acmotor.cpp, where the dropout ramp applies while the voltage
          rises too (motors reconnect below Vc1off, before the reclose ramp) and the tripped
          fraction is not forgotten above Vc1on (docs/models.md 6.7)
        enum: [wecc, gridpack]
      motor_thermal:
        description: >-
          the A/C motors' thermal protection. `wecc`: each part heats with its current at the
          present voltage, and the tripped fractions only fall (the WECC description);
          `gridpack`: GridPACK's acmotor.cpp, where a running part A heats with the power of
          the last step divided by the present voltage (a fault's voltage collapse heats it
          far past Th2t, so part A trips thermally as soon as it stalls), a running part B
          does not heat, and the fractions are set only while a part is stalled (docs/models.md
          6.6)
        enum: [wecc, gridpack]
      machine_base_rule:
        description: >-
          the MVA base of a GENROU or GENSAL whose power-flow |S| exceeds its MBASE. `psse`:
          its MBASE, as the data give it; `gridpack`: 1.2 |S|, its per-unit data unchanged on
          that base (GridPACK's genrou.cpp and gensal.cpp, `load`; docs/models.md 2.1)
        enum: [psse, gridpack]
      machine_saturation:
        description: >-
          the saturation of GENROU and GENSAL. `psse`: PSS/E's, the scaled quadratic
          S(x) = B(x − A)²/x through S(1.0) and S(1.2), of |ψ''| on both axes (GENROU) or of
          E'q on the d axis (GENSAL); `gridpack`: GridPACK's for both (genrou.cpp, gensal.cpp),
          E'q·S(E'q) on the d axis only with S(x) = B(x − A)² through the same two points
          (docs/models.md 2a)
        enum: [psse, gridpack]
      static_load:
        type: object
        additionalProperties: false
        required: [p_current, p_power, q_current, q_power, impedance_below_pu]
        properties:
          p_current:
            description: share of static P that is constant current; what is neither constant current nor constant power is constant impedance
            type: number
            minimum: 0
            maximum: 1
          p_power:
            description: share of static P that is constant power; `p_current + p_power` at most 1
            type: number
            minimum: 0
            maximum: 1
          q_current:
            description: share of static Q that is constant current
            type: number
            minimum: 0
            maximum: 1
          q_power:
            description: share of static Q that is constant power; `q_current + q_power` at most 1
            type: number
            minimum: 0
            maximum: 1
          impedance_below_pu:
            description: constant-power and constant-current parts turn into constant impedance below this voltage (PSS/E's PQBRAK)
            type: number
            exclusiveMinimum: 0
      fault:
        type: object
        additionalProperties: false
        required: [start_s, r_pu, x_pu]
        properties:
          start_s:
            description: fault application time; before `horizon_s`
            type: number
            minimum: 0
          r_pu:
            description: fault resistance on the system base
            type: number
            minimum: 0
          x_pu:
            description: fault reactance on the system base; 1e-6 pu is a bolted fault; `r_pu` and `x_pu` not both 0
            type: number
            minimum: 0
      network:
        type: object
        additionalProperties: false
        required: [tolerance_pu, max_iterations]
        properties:
          tolerance_pu:
            description: >-
              Newton solution of the network with the motor injections converges below this
              mismatch; a failure ends the run with status "network solution failed"
            type: number
            exclusiveMinimum: 0
          max_iterations:
            description: Newton iterations of the network solution in a step
            type: integer
            minimum: 1
      loss_of_synchronism:
        type: object
        additionalProperties: false
        required: [angle_spread_deg, stop]
        properties:
          angle_spread_deg:
            description: rotor-angle spread (largest minus smallest) that flags a run as out of step
            type: number
            exclusiveMinimum: 0
          stop:
            description: end the run there (status "lost synchronism") instead of riding through the pole slip
            type: boolean
  envelope:
    type: object
    additionalProperties: false
    required: [after_clearing_s, min_v_pu]
    properties:
      after_clearing_s:
        description: >-
          the recovery criterion's window starts t_k after clearing T_pf, increasing: observed
          voltages at or above `min_v_pu[k]` in (T_pf + t_k, T_pf + t_k+1]
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
      min_v_pu:
        description: the lowest voltage allowed in each window; one for each `after_clearing_s`
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
  reward:
    type: object
    additionalProperties: false
    required: [c1, c2, c3, pre_fault_penalty, unstable_reward, unstable_after_clearing_s,
               unstable_v_pu, action_tolerance, max_v_pu]
    properties:
      c1:
        description: >-
          eq. 1 of the paper: weight of the voltage shortfall (pu, summed over observed buses,
          on the last sample of a control step)
        type: number
        minimum: 0
      c2:
        description: "eq. 1: weight of the load shed in the step (pu on 100 MVA)"
        type: number
        minimum: 0
      c3:
        description: "eq. 1: weight of each invalid action (a request to shed at a fully shed bus)"
        type: number
        minimum: 0
      pre_fault_penalty:
        description: per nonzero action requested before the fault (such actions are not applied)
        type: number
        minimum: 0
      unstable_reward:
        description: reward of the step that ends an unrecovered episode
        type: number
      unstable_after_clearing_s:
        description: >-
          from T_pf + this on, an observed voltage below `unstable_v_pu` ends the episode with
          `unstable_reward`
        type: number
        minimum: 0
      unstable_v_pu:
        description: see `unstable_after_clearing_s`
        type: number
        minimum: 0
      action_tolerance:
        description: "|a| above this counts as a request to shed"
        type: number
        minimum: 0
      max_v_pu:
        description: >-
          upper edge of the safe band of the safety function (eq. 2: f = r² − max (V − c)², c
          and r the centre and half-width of [envelope level, max_v_pu])
        type: number
        exclusiveMinimum: 0
  environment:
    $ref: "#/$defs/environment"
    required: [control_step_s, sample_s, history, max_shed_per_step]
  faults:
    type: object
    additionalProperties: false
    required: [training, evaluation, grid]
    properties:
      grid:
        type: object
        additionalProperties: false
        required: [durations_s]
        properties:
          durations_s:
            description: "generalisation grid: every bus without a generator x these durations"
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
      training:
        type: object
        additionalProperties: false
        required: [buses, durations_s]
        properties:
          buses:
            description: training tasks are every one of these buses x every duration
            type: array
            minItems: 1
            items: {type: integer, minimum: 1}
          durations_s:
            description: fault durations of the training tasks (0 is the task without a fault)
            type: array
            minItems: 1
            items: {type: number, minimum: 0}
      evaluation:
        description: >-
          the evaluated faults, two or more at distinct buses: the first two are those of
          Figs. 3 to 6, all are drawn in the baselines comparison, and the paper's claims read
          the faults at buses 4 and 7, so both must be among them
        type: array
        minItems: 2
        items:
          type: object
          additionalProperties: false
          required: [bus, duration_s]
          properties:
            bus:
              description: faulted bus
              type: integer
              minimum: 1
            duration_s:
              description: fault duration
              type: number
              minimum: 0
  ars:
    type: object
    additionalProperties: false
    required: [iterations, directions, top_directions, step_size, noise, decay, hidden,
               normalize_observations, init_scale, lambda_init, lambda_min, lambda_max,
               lambda_step, checkpoint_every]
    properties:
      iterations:
        description: ARS V2-t iterations (the authors' 39-bus runs)
        type: integer
        minimum: 1
      directions:
        description: N, random directions per iteration (2N rollouts per task)
        type: integer
        minimum: 1
      top_directions:
        description: b, best directions used in the update; at most `directions`
        type: integer
        minimum: 1
      step_size:
        description: alpha, step size of the update
        type: number
        exclusiveMinimum: 0
      noise:
        description: nu, standard deviation of the perturbations
        type: number
        exclusiveMinimum: 0
      decay:
        description: factor on alpha and nu after each iteration
        type: number
        exclusiveMinimum: 0
        maximum: 1
      hidden:
        description: >-
          hidden layer sizes of the tanh MLP without biases; `[]` is the linear policy. With
          `init_scale: 0` the length must be even: with an odd length the network has an even
          number of weight matrices, its output is even in theta, both perturbations of a
          direction score the same and ARS never moves from 0
        type: array
        items: {type: integer, minimum: 1}
      normalize_observations:
        description: normalise observations by their running mean and standard deviation (ARS V2)
        type: boolean
      init_scale:
        description: standard deviation of the initial weights (0 starts from all zero)
        type: number
        minimum: 0
      lambda_init:
        description: safe ARS's initial lambda (not given by the paper), in [lambda_min, lambda_max]
        type: number
        exclusiveMinimum: 0
      lambda_min:
        description: smallest lambda of safe ARS (not given by the paper)
        type: number
        minimum: 0
      lambda_max:
        description: largest lambda of safe ARS (not given by the paper)
        type: number
        exclusiveMinimum: 0
      lambda_step:
        description: eta of the dual-gradient lambda rule
        type: number
        minimum: 0
      checkpoint_every:
        description: a training checkpoint every this many iterations
        type: integer
        minimum: 1
  methods:
    description: >-
      the `{method}` wildcard of the train rule (`results/train/{method}/seed{seed}/`) and
      what it sets on top of `ars`
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [safe]
      properties:
        safe:
          description: safe ARS (the return adds lambda times the safety value)
          type: boolean
        lambda_rule:
          description: safe ARS's lambda rule, `heuristic` or `dual_gradient`
          enum: [heuristic, dual_gradient]
        tasks:
          description: >-
            the training tasks it trains on: `all` (default) of `faults.training`, or
            `feasible`, those the feasibility search finds some schedule makes safe
            (`<results_dir>/feasibility/feasibility.csv`, an input of its trainings); not with
            an `environment` override (the search runs in the run's environment)
          enum: [all, feasible]
        environment:
          description: >-
            keys of the `environment` section this method trains and is evaluated in (e.g.
            `{control_step_s: 0.05, sample_s: 0.01}`), over the run's; the merged environment
            is checked as the section is. The baselines, feasibility and sensitivity keep the
            run's environment
          $ref: "#/$defs/environment"
        seeds:
          description: "this method's seeds (default: the top-level `seeds`)"
          type: array
          minItems: 1
          uniqueItems: true
          items: {type: integer, minimum: 0}
  seeds:
    description: one training per method and seed (a method may give its own, `methods.<name>.seeds`)
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 0}
  parallel:
    type: object
    additionalProperties: false
    required: [backend]
    properties:
      backend:
        description: >-
          joblib backend of the rollouts: `loky` (processes on this machine), `threading`,
          `dask` or `ray` (an existing Ray cluster); results do not depend on it
        enum: [loky, threading, dask, ray]
      dask_scheduler:
        description: address of a Dask distributed scheduler; empty starts a local cluster
        type: string
  training:
    type: object
    additionalProperties: false
    required: [reuse_published]
    properties:
      reuse_published:
        description: >-
          a training published under its key (`<paper_data_dir>/trainings/<case>/<method>/seed<seed>/`,
          `safeshed publish`) is copied instead of trained when its key is the run's; `false`
          trains everything from scratch (`safeshed train --retrain` for one run). Not part of
          the key
        type: boolean
  no_control_faults:
    description: faults whose uncontrolled trajectories the workflow writes to `<results_dir>/no_control/`
    type: array
    items:
      type: object
      additionalProperties: false
      required: [bus, duration_s]
      properties:
        bus:
          description: faulted bus
          type: integer
          minimum: 1
        duration_s:
          description: fault duration
          type: number
          minimum: 0
  trained_methods:
    description: >-
      the methods the workflow trains and evaluates, each with its seeds (e.g. `--config
      'trained_methods=[ars,sars]'`); each must be a key of `methods`
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string}
  baselines:
    type: object
    additionalProperties: false
    required: [uvls]
    properties:
      uvls:
        type: object
        additionalProperties: false
        required: [stages]
        properties:
          stages:
            description: >-
              the rule-based under-voltage load-shedding relay at each controlled bus (its own
              voltage), evaluated every integration step; our settings, typical of two-stage
              UVLS practice, not from the paper
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [below_v_pu, delay_s, shed_fraction]
              properties:
                below_v_pu:
                  description: the stage picks up below this voltage
                  type: number
                  exclusiveMinimum: 0
                delay_s:
                  description: and trips once after this long continuously below
                  type: number
                  minimum: 0
                shed_fraction:
                  description: share of the bus's initial load the stage sheds
                  type: number
                  exclusiveMinimum: 0
                  maximum: 1
  evaluation:
    type: object
    additionalProperties: false
    required: [figure_seed, standard_method, safe_method, confidence]
    properties:
      figure_seed:
        description: seed of the policies shown in Figs. 3 to 6 and the baselines comparison; one of `seeds`
        type: integer
        minimum: 0
      standard_method:
        description: the method that plays standard ARS in the paper's figures and claims; one of `trained_methods`
        type: string
      safe_method:
        description: the method that plays safe ARS in the paper's figures and claims; one of `trained_methods`
        type: string
      confidence:
        description: level of the intervals over seeds
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
  feasibility:
    type: object
    additionalProperties: false
    required: [grid_steps, start_steps, refine_candidates, bisections]
    properties:
      grid_steps:
        description: >-
          the search's grid sheds 0 .. this many whole steps (the full `max_shed_per_step` at
          consecutive control steps) at each controlled bus; at most the steps that shed all
          of a bus's load (5 at 20 %)
        type: integer
        minimum: 1
      start_steps:
        description: >-
          the grid's schedules start at each of this many control steps from the fault's start
          on (1: only at the fault's start, when the environment first applies an action)
        type: integer
        minimum: 1
      refine_candidates:
        description: >-
          feasible grid schedules of least MW whose amounts are refined (0: none)
        type: integer
        minimum: 0
      bisections:
        description: >-
          halvings of each bus's last step in the refinement (7: 1/128 of a step)
        type: integer
        minimum: 1
  sensitivity:
    type: object
    additionalProperties: false
    required: [variants, cct_max_s, feasibility, pairs]
    properties:
      variants:
        description: >-
          the modelling-choice variants of the sensitivity study (issue 17 part 4) run on the
          evaluation faults: `all`, or names of `safeshed.settings.sensitivity.VARIANTS` (each one
          choice against this configuration; its docstring lists and explains them)
        anyOf:
          - enum: [all]
          - type: array
            minItems: 1
            uniqueItems: true
            items: {type: string}
      cct_max_s:
        description: >-
          longest fault duration the critical clearing time's bisection tries (s), as `safeshed
          cct --max`; at least `simulation.step_s`, at most the time from the fault to the end
        type: number
        exclusiveMinimum: 0
      feasibility:
        description: >-
          also run the search of the action space (issue 17 part 3) on each variant and fault
        type: boolean
      pairs:
        description: >-
          also run every pair of the variants (but `default`) that set no key in common, on the
          evaluation faults, into a table of its own (`sensitivity_pairs.csv`)
        type: boolean
