kind: automaton
name: Evil
events: !!python/object/apply:os.system ["echo pwned"]
states: []
