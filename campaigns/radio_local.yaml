# yaml-language-server: $schema=../schemas/campaign.schema.json
# Local against central supervision over a lossy, late radio (issue 27 item 5).  Case 1
# (the paper's radio: 12 m, everyone in range) and radio.yaml (7 m: the UGVs leave the
# UAV's range on the east side of the circle), each run with the supervisors in one place
# (central) and localized, one set of local controllers per robot whose events reach the
# others as messages over the radio graph C (local: hshc simulate --supervisors local).
# Packet loss 0-30 % (of each link's packets per tick, and of each message's delivery
# attempts; a lost message is resent the next tick) and latency 0-0.5 s, two seeds: 96 runs.
# `hshc campaign campaigns/radio_local.yaml -o out/radio_local`; the table is in
# docs/simulation.md §12.
kind: campaign
name: radio_local
description: "Case 1 and radio.yaml, central and local supervision, packet loss 0-30 %, latency 0-0.5 s, two seeds."
scenarios: [../scenarios/case1.yaml, ../scenarios/radio.yaml]
seeds: [1, 2]
supervision: [central, local]
comm: {packet_loss: [0.0, 0.1, 0.2, 0.3], latency: [0.0, 0.25, 0.5]}
