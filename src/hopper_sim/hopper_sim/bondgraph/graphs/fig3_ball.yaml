# Fig. 3 of the paper: impact of a ball with the ground (Section 3, Eq. 1-10).
# Format: docs/bondgraph.md. Reconstructed from the text (the figure itself is an image): the ground has
# zero velocity, so its velocity junction is left out (the paper says so) and the spring's displacement
# is the relative displacement y_r = y_B of Eq. 4; spring and damper are switched by swi (Eq. 7-8).
name: fig3_ball
title: "Fig. 3: ball-ground impact"
description: Ball (I) under gravity (Se) on a spring-damper ground (C, R) switched on while y_r <= 0.
parameters:            # symbol: parameter of config/hopper.yaml
  m: ball.m
  k: ball.k
  b: ball.b
  h: ball.h
  g: scenario.g
inputs: {}
junctions:
  - {name: v_ball, type: '1', label: "1: V_B", at: [0.0, 0.0]}
elements:
  - {name: gravity, type: Se, value: -m*g, label: "Se: -m g", at: [-1.6, 0.0]}
  - {name: ball, type: I, value: m, initial: '0', label: "I: m", at: [0.0, 1.3]}
  - {name: ground, type: C, value: "k*swi(0, q_ground)", initial: h, label: "C: k swi(0, y_r)", at: [1.6, 0.0]}
  - {name: damper, type: R, value: "b*swi(0, q_ground)", label: "R: b swi(0, y_r)", at: [0.0, -1.3]}
bonds:                 # positive power from -> to
  - {id: '1', from: gravity, to: v_ball}
  - {id: '2', from: v_ball, to: ball}
  - {id: '3', from: v_ball, to: ground}
  - {id: '4', from: v_ball, to: damper}
outputs:               # in bond variables e_ID, f_ID and states
  y_B: q_ground
  V_B: f_2
  F: -(e_3 + e_4)
