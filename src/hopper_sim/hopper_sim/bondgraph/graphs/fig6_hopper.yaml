# Fig. 6 of the paper: the two-mass hopper with the toe-ground port and the limiters (Section 4, Eq. 11-12).
# Format: docs/bondgraph.md. Reconstructed from the text and Eq. 11-12 (the figure is an image), with the
# core's literal reading of the limiters (spring-dampers fixed in the ground frame {A}, each acting on its
# own mass; K_g, R_g as the ground). Bond numbers 12, 14, 15, 17 are the paper's (Fig. 8 uses them); the
# others are ours. The motor force F_m is an input (a source between body and toe through a 0-junction).
name: fig6_hopper
title: "Fig. 6: hopper with toe-ground port and limiters"
description: Body and toe (I) joined by the motor (Se F_m on a 0-junction), weights, ground and limiters (C, R).
parameters:
  m_b: robot.m_b
  m_t: robot.m_t
  k_g: robot.k_g
  r_g: robot.r_g
  l_b: robot.l_b
  z_bus: robot.z_bus
  z_bls: robot.z_bls
  z_tus: robot.z_tus
  g: scenario.g
  h0: scenario.drop_height
inputs:                # symbol: default (hopper bondgraph simulate); the check drives it from a run
  F_m: '0'
junctions:
  - {name: toe_j, type: '1', label: "1: v_t", at: [0.0, 0.0]}
  - {name: body_j, type: '1', label: "1: v_b", at: [0.0, 4.0]}
  - {name: motor_j, type: '0', label: "0: F_m", at: [0.0, 2.0]}
  - {name: ground_j, type: '1', label: "1: v_t - v_G", at: [0.0, -2.0]}
elements:
  - {name: motor, type: Se, value: F_m, label: "Se: F_m", at: [-2.2, 2.0]}
  - {name: toe, type: I, value: m_t, initial: '0', label: "I: m_t", at: [2.2, 0.6]}
  - {name: body, type: I, value: m_b, initial: '0', label: "I: m_b", at: [2.2, 4.6]}
  - {name: toe_weight, type: Se, value: -m_t*g, label: "Se: -m_t g", at: [-2.2, 0.6]}
  - {name: body_weight, type: Se, value: -m_b*g, label: "Se: -m_b g", at: [-2.2, 4.6]}
  - {name: ground, type: C, value: "k_g*swi(0, q_ground)", initial: h0, label: "C: K_g swi", at: [-1.4, -3.3]}
  - {name: ground_damper, type: R, value: "r_g*swi(0, q_ground)", label: "R: R_g swi", at: [1.4, -3.3]}
  - {name: toe_stop, type: C, value: "k_g*swi(q_toe_stop, 0)", initial: h0 - z_tus, label: "C: tus", at: [2.2, -0.6]}
  - {name: toe_stop_damper, type: R, value: "r_g*swi(q_toe_stop, 0)", label: "R: tus", at: [-2.2, -0.6]}
  - {name: body_floor, type: C, value: "k_g*swi(0, q_body_floor)", initial: h0 + l_b - z_bls, label: "C: bls",
     at: [2.2, 3.4]}
  - {name: body_floor_damper, type: R, value: "r_g*swi(0, q_body_floor)", label: "R: bls", at: [-2.2, 3.4]}
  - {name: body_ceiling, type: C, value: "k_g*swi(q_body_ceiling, 0)", initial: h0 + l_b - z_bus, label: "C: bus",
     at: [1.2, 5.4]}
  - {name: body_ceiling_damper, type: R, value: "r_g*swi(q_body_ceiling, 0)", label: "R: bus", at: [-1.2, 5.4]}
bonds:
  - {id: '18', from: motor, to: motor_j}
  - {id: '15', from: motor_j, to: toe_j}
  - {id: '16', from: body_j, to: motor_j}
  - {id: '14', from: toe_j, to: toe}
  - {id: '17', from: body_j, to: body}
  - {id: '13', from: toe_weight, to: toe_j}
  - {id: '23', from: body_weight, to: body_j}
  - {id: '12', from: ground_j, to: toe_j}
  - {id: '4', from: ground_j, to: ground}
  - {id: '5', from: ground_j, to: ground_damper}
  - {id: '6', from: toe_j, to: toe_stop}
  - {id: '7', from: toe_j, to: toe_stop_damper}
  - {id: '8', from: body_j, to: body_floor}
  - {id: '9', from: body_j, to: body_floor_damper}
  - {id: '10', from: body_j, to: body_ceiling}
  - {id: '11', from: body_j, to: body_ceiling_damper}
outputs:
  z_t: q_ground
  v_t: f_14
  z_b: q_body_floor + z_bls
  v_b: f_17
  F_env: e_12
