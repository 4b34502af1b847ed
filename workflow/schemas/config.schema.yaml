$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the safeshed workflow (config/config.yaml; see config/README.md).
type: object
additionalProperties: false
required: [results_dir, logs_dir, case]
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
