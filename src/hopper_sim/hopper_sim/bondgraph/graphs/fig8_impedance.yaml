# Fig. 8 of the paper: the hopper with the impedance controller and the alpha feedback (Section 5, Eq. 13-24).
# Format: docs/bondgraph.md. Reconstructed from the junction laws quoted in the text: bonds 1, 2, 3, 12, 14,
# 15, 17, 19, 20, 21, 22 carry the paper's numbers (e12 = e14 - e15; e1 = e19 + e20 + e21;
# f1 - f2 + f3 + f22 = 0; E15 = mu_H E1); the others are ours. The controller is a virtual 1-junction with
# I: M_c, R: R_c, C: 1/K_c (Eq. 15) fed through a 0-junction by the reference flow (Sf, Eq. 27), the sensed
# motor stroke rate v_t - v_b (MSf, bond 3) and the body feedback alpha v_b (MSf, bond 22); the motor is an
# effort amplifier mu_H e_1 (MSe, Eq. 16). The robot part is that of Fig. 6. alpha is a parameter here
# (controller.alpha_fixed): the Eq. 25 law is a signal loop, not part of the graph.
name: fig8_impedance
title: "Fig. 8: hopper with impedance controller and alpha feedback"
description: Fig. 6 with the motor driven by mu_H times the effort of a virtual M_c, R_c, K_c impedance.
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
  mu_h: impedance.mu_h
  m_c: impedance.m_c
  r_c: impedance.r_c
  k_c: impedance.k_c
  alpha: controller.alpha_fixed
  A: reference.amplitude
inputs:                # Eq. 27 (1 Hz), as the core's hop reference
  f_ref: 4*A*pi*cos(2*pi*t + pi)*swi(sin(2*pi*t + pi), 0)
junctions:
  - {name: ctrl_0, type: '0', label: "0: e_1", at: [-5.0, 2.0]}
  - {name: ctrl_1, type: '1', label: "1: f_1", at: [-7.5, 2.0]}
  - {name: toe_j, type: '1', label: "1: v_t", at: [0.0, 0.0]}
  - {name: body_j, type: '1', label: "1: v_b", at: [0.0, 4.0]}
  - {name: motor_j, type: '0', label: "0: F_m", at: [0.0, 2.0]}
  - {name: ground_j, type: '1', label: "1: v_t - v_G", at: [0.0, -2.0]}
elements:
  - {name: motor, type: MSe, value: mu_h*e_1, label: "MSe: mu_H e_1", at: [-2.2, 2.0]}
  - {name: reference, type: Sf, value: f_ref, label: "Sf: f_ref", at: [-5.0, 3.4]}
  - {name: m_c, type: I, value: m_c, label: "I: M_c", at: [-7.5, 3.4]}
  - {name: r_c, type: R, value: r_c, label: "R: R_c", at: [-9.0, 2.0]}
  - {name: k_c, type: C, value: k_c, initial: '0', label: "C: 1/K_c", at: [-7.5, 0.6]}
  - {name: sense_stroke, type: MSf, value: f_18, label: "MSf: f_18 = v_t - v_b", at: [-5.0, 0.6]}
  - {name: sense_body, type: MSf, value: alpha*f_17, label: "MSf: alpha f_17", at: [-3.6, 3.4]}
  - {name: toe, type: I, value: m_t, initial: -4*pi*A*m_t, label: "I: m_t", at: [2.2, 0.6]}
  - {name: body, type: I, value: m_b, initial: -4*pi*A*m_b, label: "I: m_b", at: [2.2, 4.6]}
  - {name: toe_weight, type: Se, value: -m_t*g, label: "Se: -m_t g", at: [-2.2, 0.6]}
  - {name: body_weight, type: Se, value: -m_b*g, label: "Se: -m_b g", at: [-2.2, 4.6]}
  - {name: ground, type: C, value: "k_g*swi(0, q_ground)", initial: '0', label: "C: K_g swi", at: [-1.4, -3.3]}
  - {name: ground_damper, type: R, value: "r_g*swi(0, q_ground)", label: "R: R_g swi", at: [1.4, -3.3]}
  - {name: toe_stop, type: C, value: "k_g*swi(q_toe_stop, 0)", initial: -z_tus, label: "C: tus", at: [2.2, -0.6]}
  - {name: toe_stop_damper, type: R, value: "r_g*swi(q_toe_stop, 0)", label: "R: tus", at: [-2.2, -0.6]}
  - {name: body_floor, type: C, value: "k_g*swi(0, q_body_floor)", initial: l_b - z_bls, label: "C: bls",
     at: [2.2, 3.4]}
  - {name: body_floor_damper, type: R, value: "r_g*swi(0, q_body_floor)", label: "R: bls", at: [-2.2, 3.4]}
  - {name: body_ceiling, type: C, value: "k_g*swi(q_body_ceiling, 0)", initial: l_b - z_bus, label: "C: bus",
     at: [1.2, 5.4]}
  - {name: body_ceiling_damper, type: R, value: "r_g*swi(q_body_ceiling, 0)", label: "R: bus", at: [-1.2, 5.4]}
bonds:
  - {id: '2', from: reference, to: ctrl_0}
  - {id: '1', from: ctrl_0, to: ctrl_1}
  - {id: '19', from: ctrl_1, to: m_c}
  - {id: '20', from: ctrl_1, to: r_c}
  - {id: '21', from: ctrl_1, to: k_c}
  - {id: '3', from: ctrl_0, to: sense_stroke}
  - {id: '22', from: ctrl_0, to: sense_body}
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
  F_m: e_18
port:                  # Y_rob(s) = F_14 / E_12 (Eq. 24): the ground replaced by an effort source
  junction: ground_j
  effort: E_env
  output: f_14
  zero: [g, f_ref]     # weights and reference left out, as the paper does for Eq. 13-24
  switches: 0          # ground and limiters disengaged
