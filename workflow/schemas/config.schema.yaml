$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the safeshed workflow (config/config.yaml; see config/README.md).
type: object
additionalProperties: false
required: [results_dir, logs_dir, case, simulation, envelope, reward, environment, faults,
           ars, methods, seeds, parallel, no_control_faults, figures_dir, paper_pdf,
           baselines, evaluation, trained_methods]
properties:
  results_dir:
    type: string
    minLength: 1
  logs_dir:
    type: string
    minLength: 1
  figures_dir:
    type: string
    minLength: 1
  paper_pdf:
    type: string
    pattern: "\\.pdf$"
  case:
    type: object
    additionalProperties: false
    required: [name, tables_dir, load_centre, motor_share, motor_buses, controlled_buses,
               observed_buses, power_flow]
    properties:
      name:
        type: string
        pattern: "^[A-Za-z0-9_.-]+$"
      tables_dir:
        type: string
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
              r_pu: {type: number, minimum: 0}
              x_pu: {type: number}
              ratio_pu: {type: number, exclusiveMinimum: 0}
          buses:
            type: array
            items:
              type: object
              additionalProperties: false
              required: [bus, load_bus, move_load]
              properties:
                bus: {type: integer, minimum: 1}
                load_bus: {type: integer, minimum: 1}
                move_load: {type: boolean}
                added_p_mw: {type: number}
                added_q_mvar: {type: number}
      motor_share:
        type: number
        minimum: 0
        maximum: 1
      motor_buses: &buslist
        type: array
        uniqueItems: true
        items: {type: integer, minimum: 1}
      controlled_buses: *buslist
      observed_buses: *buslist
      power_flow:
        type: object
        additionalProperties: false
        required: [tolerance_pu, max_iterations]
        properties:
          tolerance_pu: {type: number, exclusiveMinimum: 0}
          max_iterations: {type: integer, minimum: 1}
  simulation:
    type: object
    additionalProperties: false
    required: [step_s, horizon_s, motors, q0_rule, swing_equation, b_restall, motor_logic,
               static_load, fault, network, loss_of_synchronism]
    properties:
      step_s: {type: number, exclusiveMinimum: 0}
      horizon_s: {type: number, exclusiveMinimum: 0}
      motors: {type: boolean}
      q0_rule: {enum: [a, b]}
      swing_equation: {enum: [power, torque]}
      b_restall: {type: boolean}
      motor_logic: {enum: [per_step, convergent]}
      static_load:
        type: object
        additionalProperties: false
        required: [p_current, p_power, q_current, q_power, power_to_impedance_below_pu]
        properties:
          p_current: &share {type: number, minimum: 0, maximum: 1}
          p_power: *share
          q_current: *share
          q_power: *share
          power_to_impedance_below_pu: {type: number, exclusiveMinimum: 0}
      fault:
        type: object
        additionalProperties: false
        required: [start_s, r_pu, x_pu]
        properties:
          start_s: {type: number, minimum: 0}
          r_pu: {type: number, minimum: 0}
          x_pu: {type: number, minimum: 0}
      network:
        type: object
        additionalProperties: false
        required: [tolerance_pu, max_iterations]
        properties:
          tolerance_pu: {type: number, exclusiveMinimum: 0}
          max_iterations: {type: integer, minimum: 1}
      loss_of_synchronism:
        type: object
        additionalProperties: false
        required: [angle_spread_deg, stop]
        properties:
          angle_spread_deg: {type: number, exclusiveMinimum: 0}
          stop: {type: boolean}
  envelope:
    type: object
    additionalProperties: false
    required: [after_clearing_s, min_v_pu]
    properties:
      after_clearing_s: {type: array, minItems: 1, items: {type: number, minimum: 0}}
      min_v_pu: {type: array, minItems: 1, items: {type: number, minimum: 0}}
  reward:
    type: object
    additionalProperties: false
    required: [c1, c2, c3, pre_fault_penalty, unstable_reward, unstable_after_clearing_s,
               unstable_v_pu, action_tolerance, max_v_pu]
    properties:
      c1: {type: number, minimum: 0}
      c2: {type: number, minimum: 0}
      c3: {type: number, minimum: 0}
      pre_fault_penalty: {type: number, minimum: 0}
      unstable_reward: {type: number}
      unstable_after_clearing_s: {type: number, minimum: 0}
      unstable_v_pu: {type: number, minimum: 0}
      action_tolerance: {type: number, minimum: 0}
      max_v_pu: {type: number, exclusiveMinimum: 0}
  environment:
    type: object
    additionalProperties: false
    required: [control_step_s, sample_s, history, max_shed_per_step]
    properties:
      control_step_s: {type: number, exclusiveMinimum: 0}
      sample_s: {type: number, exclusiveMinimum: 0}
      history: {type: integer, minimum: 1}
      max_shed_per_step: {type: number, exclusiveMinimum: 0, maximum: 1}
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
          durations_s: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
      training:
        type: object
        additionalProperties: false
        required: [buses, durations_s]
        properties:
          buses: {type: array, minItems: 1, items: {type: integer, minimum: 1}}
          durations_s: {type: array, minItems: 1, items: {type: number, minimum: 0}}
      evaluation:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [bus, duration_s]
          properties:
            bus: {type: integer, minimum: 1}
            duration_s: {type: number, minimum: 0}
  ars:
    type: object
    additionalProperties: false
    required: [iterations, directions, top_directions, step_size, noise, decay, hidden,
               normalize_observations, init_scale, lambda_init, lambda_min, lambda_max,
               lambda_step, checkpoint_every]
    properties:
      iterations: {type: integer, minimum: 1}
      directions: {type: integer, minimum: 1}
      top_directions: {type: integer, minimum: 1}
      step_size: {type: number, exclusiveMinimum: 0}
      noise: {type: number, exclusiveMinimum: 0}
      decay: {type: number, exclusiveMinimum: 0, maximum: 1}
      hidden: {type: array, items: {type: integer, minimum: 1}}
      normalize_observations: {type: boolean}
      init_scale: {type: number, minimum: 0}
      lambda_init: {type: number, exclusiveMinimum: 0}
      lambda_min: {type: number, minimum: 0}
      lambda_max: {type: number, exclusiveMinimum: 0}
      lambda_step: {type: number, minimum: 0}
      checkpoint_every: {type: integer, minimum: 1}
  methods:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [safe]
      properties:
        safe: {type: boolean}
        lambda_rule: {enum: [heuristic, dual_gradient]}
  seeds:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 0}
  parallel:
    type: object
    additionalProperties: false
    required: [backend]
    properties:
      backend: {enum: [loky, threading, dask, ray]}
      dask_scheduler: {type: string}
  no_control_faults:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [bus, duration_s]
      properties:
        bus: {type: integer, minimum: 1}
        duration_s: {type: number, minimum: 0}
  trained_methods:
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
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [below_v_pu, delay_s, shed_fraction]
              properties:
                below_v_pu: {type: number, exclusiveMinimum: 0}
                delay_s: {type: number, minimum: 0}
                shed_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
  evaluation:
    type: object
    additionalProperties: false
    required: [figure_seed, standard_method, safe_method, confidence]
    properties:
      figure_seed: {type: integer, minimum: 0}
      standard_method: {type: string}
      safe_method: {type: string}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
