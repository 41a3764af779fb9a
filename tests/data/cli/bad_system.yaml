kind: system
name: broken_factory
description: The factory with a specification bound to a role no instance fills.
instances:
  - {name: m1, model: ../../../models/factory/m1.yaml}
specifications:
  - {name: Buffer, file: ../../../specs/factory/buffer.yaml, bind: {m1: m1, m2: nobody}}
