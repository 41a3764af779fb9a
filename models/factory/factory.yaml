# yaml-language-server: $schema=../../schemas/system.schema.json
kind: system
name: factory
description: M1 feeds n_m2 copies of M2 through a one-slot buffer.
parameters: {n_m2: 1}
policies: ../../specs/factory/policies.yaml
instances:
  - {name: m1, model: m1.yaml}
  - {name: "m2_{i}", model: m2.yaml, count: n_m2}
specifications:
  - {name: Buffer, file: ../../specs/factory/buffer.yaml, bind: {m1: m1, m2: all}}
synthesis: {mode: modular}
