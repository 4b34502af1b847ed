$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the safeshed workflow (config/config.yaml; see config/README.md).
type: object
additionalProperties: false
required: [results_dir, logs_dir, case, simulation, envelope, no_control_faults]
properties:
  results_dir:
    type: string
    minLength: 1
  logs_dir:
    type: string
    minLength: 1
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
    required: [step_s, horizon_s, motors, q0_rule, swing_equation, b_restall, static_load, fault, network,
               loss_of_synchronism]
    properties:
      step_s: {type: number, exclusiveMinimum: 0}
      horizon_s: {type: number, exclusiveMinimum: 0}
      motors: {type: boolean}
      q0_rule: {enum: [a, b]}
      swing_equation: {enum: [power, torque]}
      b_restall: {type: boolean}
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
  no_control_faults:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [bus, duration_s]
      properties:
        bus: {type: integer, minimum: 1}
        duration_s: {type: number, minimum: 0}
