# Boundary control (docs/architecture.md): the stress servo of walls and cell, the servo phases'
# stop rules, the consolidation loop, the growth to stress and the rest check. Above dem, below
# every protocol that drives a boundary (packing, triaxial, study).
grainlab_add_module(NAME control
  SOURCES stress_servo.cpp stop_rules.cpp consolidation.cpp growth.cpp rest.cpp
  PUBLIC_DEPS grainlab::dem)
