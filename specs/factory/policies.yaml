# yaml-language-server: $schema=../../schemas/policies.schema.json
kind: policies
name: factory_policies
description: Policies of the small factory.
policies:
  - {id: POL1, title: "No underflow", text: "An M2 machine may start only when the buffer holds a part."}
  - {id: POL2, title: "No overflow", text: "M1 may not put a part into a full buffer."}
