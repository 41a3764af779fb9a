"""The loop: the tick and its phases, the runtime, event generators, supervision."""
