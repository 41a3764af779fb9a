"""The physical world: the PyBullet scene, bodies, sensors, radio network, faults."""
